extends: [../../../../configs/constrained/conditions/drag.yaml, ../methods/ppc.yaml]
name: tuned_drag_ppc
