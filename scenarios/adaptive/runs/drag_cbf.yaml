extends: [../../../configs/adaptive/conditions/drag.yaml, ../../../configs/adaptive/methods/cbf.yaml]
name: drag_cbf
