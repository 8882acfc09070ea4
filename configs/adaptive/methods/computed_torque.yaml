# Computed torque (kp = 400, kd = 40) on the controller's model: the non-adaptive reference of the model-based laws.
controller: {kind: computed_torque}
