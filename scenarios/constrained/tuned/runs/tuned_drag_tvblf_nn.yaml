extends: [../../../../configs/constrained/conditions/drag.yaml, ../../../../configs/constrained/tuned/methods/tvblf_nn.yaml]
name: tuned_drag_tvblf_nn
