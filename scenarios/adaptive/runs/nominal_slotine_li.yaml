extends: [../../../configs/adaptive/conditions/nominal.yaml, ../../../configs/adaptive/methods/slotine_li.yaml]
name: nominal_slotine_li
