extends: [../../../../configs/constrained/tuned/conditions/wide_noise.yaml, ../../../../configs/constrained/tuned/methods/c3_tvblf_nn.yaml]
name: c3_wide_noise_tvblf_nn
