name: panda_circle_computed_torque
description: >
  The Panda's flange draws a circle of radius 0.1 m in the vertical plane x = 0.307 m (normal along x), one turn
  every 4 s after a 1 s ramp from rest, its orientation held at that of Franka's "ready" pose, the posture the
  inverse kinematics starts from and pulls the elbow back to. Computed torque with a perfect model.
duration: 9.0
robot:
  model: panda
trajectory:
  kind: cartesian
  path: {kind: circle, center: [0.307, 0.0, 0.59], radius: 0.1, normal: [1.0, 0.0, 0.0], period: 4.0, ramp: 1.0}
  posture: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]   # Franka's "ready" pose
controller:
  kind: computed_torque
  kp: 400.0                  # 1/s^2: (20 rad/s)^2
  kd: 40.0                   # 1/s: critically damped
  model_error: {mass_scale: 1.0, armature: plant}
envelope:
  kind: affine
  task: {kind: tube, radius: 0.005}
