extends: [../../../../configs/constrained/conditions/drag.yaml, ../methods/tvblf_nn.yaml]
name: tuned_drag_tvblf_nn
