extends: [../../../../configs/constrained/conditions/bind.yaml, ../methods/tvblf_nn.yaml]
name: tuned_bind_tvblf_nn
