extends: [../../../../configs/constrained/tuned/conditions/wide_noise.yaml, ../../../../configs/constrained/methods/tvblf_nn.yaml]
name: wide_noise_tvblf_nn
