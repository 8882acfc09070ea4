extends: [../../../configs/adaptive/conditions/pick_payload.yaml, ../../../configs/adaptive/methods/designed.yaml]
name: pick_payload_designed
