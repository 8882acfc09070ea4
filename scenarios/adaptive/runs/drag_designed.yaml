extends: [../../../configs/adaptive/conditions/drag.yaml, ../../../configs/adaptive/methods/designed.yaml]
name: drag_designed
