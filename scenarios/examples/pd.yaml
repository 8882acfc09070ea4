extends: ../../configs/article.yaml
name: pd
description: >
  PD control with gravity compensation from a perfect model of the arm, on the Fig. 1 reference (sin t on every
  joint). Gains put every joint near 20 rad/s, critically damped, for the arm with its drive inertia.
duration: 20.0
controller:
  kind: pd
  kp: [2000.0, 3000.0, 1500.0, 1500.0, 500.0, 400.0, 400.0]   # N m/rad
  kd: [200.0, 300.0, 150.0, 150.0, 50.0, 40.0, 40.0]          # N m s/rad
  gravity_compensation: true
  model_error: {mass_scale: 1.0, armature: plant}
