extends: [../../../configs/adaptive/conditions/payload.yaml, ../../../configs/adaptive/methods/designed.yaml]
name: payload_designed
