extends: [../../../../configs/constrained/conditions/drag.yaml, ../methods/funnel.yaml]
name: tuned_drag_funnel
