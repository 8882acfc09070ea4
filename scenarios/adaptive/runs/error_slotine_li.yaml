extends: [../../../configs/adaptive/conditions/error.yaml, ../../../configs/adaptive/methods/slotine_li.yaml]
name: error_slotine_li
