extends: [../../../configs/adaptive/conditions/payload.yaml, ../../../configs/adaptive/methods/tdc.yaml]
name: payload_tdc
