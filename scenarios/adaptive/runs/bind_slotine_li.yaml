extends: [../../../configs/adaptive/conditions/bind.yaml, ../../../configs/adaptive/methods/slotine_li.yaml]
name: bind_slotine_li
