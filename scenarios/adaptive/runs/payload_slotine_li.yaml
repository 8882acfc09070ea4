extends: [../../../configs/adaptive/conditions/payload.yaml, ../../../configs/adaptive/methods/slotine_li.yaml]
name: payload_slotine_li
