name: panda_circle_tvblf_nn
description: >
  The circle of panda_circle_computed_torque.yaml under the article's TVBLF neural-network law, with the Panda's
  own W_bar and k1 and the implicit velocity feedback of ../arms/panda_tvblf_nn.yaml; the law constrains the
  joints (the article's affine envelope around the joint reference the inverse kinematics made of the circle),
  envelope.task judges the flange against a 5 mm tube.
duration: 9.0
robot:
  model: panda
simulation:
  timestep: 0.001
  integrator: implicitfast
  feedback: implicit
trajectory:
  kind: cartesian
  path: {kind: circle, center: [0.307, 0.0, 0.59], radius: 0.1, normal: [1.0, 0.0, 0.0], period: 4.0, ramp: 1.0}
  posture: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]   # Franka's "ready" pose
envelope:
  kind: affine
  task: {kind: tube, radius: 0.005}
controller:
  kind: tvblf_nn
  w_bar: [30.0, 60.0, 30.0, 30.0, 1.5, 1.5, 0.3]   # kg m^2, measured (docs/arms.md)
  k1: 12.0
