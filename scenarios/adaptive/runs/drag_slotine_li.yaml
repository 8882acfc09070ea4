extends: [../../../configs/adaptive/conditions/drag.yaml, ../../../configs/adaptive/methods/slotine_li.yaml]
name: drag_slotine_li
