name: panda_circle_ppc
description: >
  The circle of panda_circle_computed_torque.yaml under low-complexity prescribed performance control (no model),
  its inner gain k2 giving the velocity gain 2 k2 / rho2 of the TVBLF law on this arm (W_bar (k2 + k1) with the
  Panda's W_bar, k1 = 12, k2 = 30), with the implicit velocity feedback the Panda's light wrist needs at 1 ms.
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
  kind: ppc
  k2: [315.0, 630.0, 315.0, 315.0, 15.75, 15.75, 3.15]   # N m: W_bar (30 + 12) / 4
