# A CBF safety filter (a1 = a2 = 20 1/s) over computed torque (kp = 400, kd = 40), on the controller's model.
controller: {kind: cbf}
