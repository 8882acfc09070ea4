extends: [../../../configs/adaptive/conditions/noise.yaml, ../../../configs/adaptive/methods/slotine_li.yaml]
name: noise_slotine_li
