name: panda_circle_task_space_pd
description: >
  The circle of panda_circle_computed_torque.yaml drawn under a task-space law written as one file
  (../laws/task_space_pd.py): resolved-acceleration PD of the flange's position and orientation through kit's
  forward kinematics, Jacobian and Jdot dq, the redundancy following the joint reference in the null space.
duration: 9.0
robot:
  model: panda
trajectory:
  kind: cartesian
  path: {kind: circle, center: [0.307, 0.0, 0.59], radius: 0.1, normal: [1.0, 0.0, 0.0], period: 4.0, ramp: 1.0}
  posture: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]   # Franka's "ready" pose
envelope:
  kind: affine
  task: {kind: tube, radius: 0.005}      # the flange within 5 mm of the circle, judged from the log
controller:
  kind: plugin
  path: ../laws/task_space_pd.py
  params: {kp: 400.0, kd: 40.0}
