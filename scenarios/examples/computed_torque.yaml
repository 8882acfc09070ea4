extends: ../../configs/article.yaml
name: computed_torque
description: >
  Computed-torque control with a perfect model (the controller's MuJoCo model equals the plant, checked against
  Pinocchio's rnea/crba in the tests) on the Fig. 1 reference. The error dynamics e'' + 40 e' + 400 e = 0 leave only
  the integrator's discretisation error (tens of microradians at 1 ms).
duration: 20.0
controller:
  kind: computed_torque
  kp: 400.0                  # 1/s^2: (20 rad/s)^2
  kd: 40.0                   # 1/s: critically damped
  model_error: {mass_scale: 1.0, armature: plant}
