extends: [../../../../configs/constrained/conditions/drag.yaml, ../../../../configs/constrained/tuned/methods/funnel.yaml]
name: tuned_drag_funnel
