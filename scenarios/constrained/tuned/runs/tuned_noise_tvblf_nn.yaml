extends: [../../../../configs/constrained/conditions/noise.yaml, ../methods/tvblf_nn.yaml]
name: tuned_noise_tvblf_nn
