extends: [../../../../configs/constrained/conditions/limits.yaml, ../../../../configs/constrained/tuned/methods/tvblf_nn.yaml]
name: tuned_limits_tvblf_nn
