extends: [../../../configs/adaptive/conditions/pick_payload.yaml, ../../../configs/adaptive/methods/slotine_li.yaml]
name: pick_payload_slotine_li
