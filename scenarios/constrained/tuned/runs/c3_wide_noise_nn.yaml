extends: [../../../../configs/constrained/tuned/conditions/wide_noise.yaml, ../../../../configs/constrained/tuned/methods/c3_nn.yaml]
name: c3_wide_noise_nn
