extends: [../../../configs/adaptive/conditions/pick_payload.yaml, ../../../configs/adaptive/methods/tdc.yaml]
name: pick_payload_tdc
