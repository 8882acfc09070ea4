extends: [../conditions/wide_noise.yaml, ../methods/c3_tvblf_nn.yaml]
name: c3_wide_noise_tvblf_nn
