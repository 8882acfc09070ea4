extends: [../../../../configs/constrained/conditions/noise.yaml, ../../../../configs/constrained/tuned/methods/tvblf_nn.yaml]
name: tuned_noise_tvblf_nn
