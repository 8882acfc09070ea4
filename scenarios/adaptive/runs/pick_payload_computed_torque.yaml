extends: [../../../configs/adaptive/conditions/pick_payload.yaml, ../../../configs/adaptive/methods/computed_torque.yaml]
name: pick_payload_computed_torque
