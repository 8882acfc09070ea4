extends: [../../../../configs/constrained/tuned/conditions/wide_noise.yaml, ../../../../configs/constrained/methods/nn.yaml]
name: wide_noise_nn
