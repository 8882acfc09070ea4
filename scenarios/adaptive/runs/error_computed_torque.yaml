extends: [../../../configs/adaptive/conditions/error.yaml, ../../../configs/adaptive/methods/computed_torque.yaml]
name: error_computed_torque
