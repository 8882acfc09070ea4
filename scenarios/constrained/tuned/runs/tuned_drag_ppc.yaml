extends: [../../../../configs/constrained/conditions/drag.yaml, ../../../../configs/constrained/tuned/methods/ppc.yaml]
name: tuned_drag_ppc
