extends: [../../../configs/adaptive/conditions/payload.yaml, ../../../configs/adaptive/methods/computed_torque.yaml]
name: payload_computed_torque
