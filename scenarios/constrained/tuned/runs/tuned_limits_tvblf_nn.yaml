extends: [../../../../configs/constrained/conditions/limits.yaml, ../methods/tvblf_nn.yaml]
name: tuned_limits_tvblf_nn
