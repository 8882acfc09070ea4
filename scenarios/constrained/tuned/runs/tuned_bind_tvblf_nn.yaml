extends: [../../../../configs/constrained/conditions/bind.yaml, ../../../../configs/constrained/tuned/methods/tvblf_nn.yaml]
name: tuned_bind_tvblf_nn
