extends: ../../../configs/article.yaml
name: iiwa_through_limits
description: >
  The iiwa14's flange passes through six via points of a closed loop around a workpiece (a wiping or inspection
  pass, 0.26 m wide and 0.16 m high, orientation held at the posture's), stopping 0.5 s at the lowest point (a
  measurement), timed from the flange's limits: 0.25 m/s, 1.5 m/s^2, 20 m/s^3. motion: through is the
  minimum-jerk spline through the points, stopping at the dwell; each piece between stops is stretched as a whole
  until its binding limit (here the speed) is met exactly (docs/tasks.md). The article's law; run it under
  controller={kind: computed_torque, kp: 400.0, kd: 40.0} or the ppc of configs/constrained/methods/ppc.yaml.
duration: 6.0
trajectory:
  kind: cartesian
  path:
    kind: waypoints
    motion: through
    points:                                     # m, world frame
      - [0.65, 0.0, 0.56]                       # top, the start (near the posture's flange, 0.673 0 0.576)
      - [0.624, -0.1299, 0.52]
      - [0.676, -0.1299, 0.44]
      - [0.65, 0.0, 0.4]                        # the lowest point: 0.5 s dwell
      - [0.624, 0.1299, 0.44]
      - [0.676, 0.1299, 0.52]
      - [0.65, 0.0, 0.56]                       # back to the top
    velocity_limit: 0.25                        # m/s, the flange's speed along the spline
    acceleration_limit: 1.5                     # m/s^2
    jerk_limit: 20.0                            # m/s^3
    dwell: [0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0]  # s
  posture: [0.0, 0.5, 0.0, -1.2, 0.0, 0.8, 0.0]   # elbow bent: the IK's seed and redundancy target
envelope:
  kind: affine
  lower: {scale: 0.2, offset: -3.14}
  upper: {scale: 1.5, offset: 3.14}
  lambda_d: 0.0
  task: {kind: tube, radius: 0.005}
