extends: [../../../configs/adaptive/conditions/drag.yaml, ../../../configs/adaptive/methods/tdc.yaml]
name: drag_tdc
