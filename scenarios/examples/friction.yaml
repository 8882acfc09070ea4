extends: ../../configs/article.yaml
name: friction
description: >
  Fig. 1's tracking task with joint friction the law does not know: viscous 0.5 N m s/rad on every joint (the
  damping iiwa_stack's URDF gives, quoted in shared/paper/derivation-notes.md) and a smoothed Coulomb term
  f_c dq / sqrt(dq^2 + 0.01^2). The Coulomb levels are ASSUMED values (no identified friction of the real arm was
  available): about 1 % of each joint's torque limit, 3.2 N m on joints 1-2, 1.8 on 3-4, 1.1 on 5, 0.4 on 6-7.
duration: 20.0
disturbances:
  - kind: joint_friction
    viscous: 0.5                                  # N m s/rad, iiwa_stack's URDF damping
    coulomb: [3.2, 3.2, 1.8, 1.8, 1.1, 0.4, 0.4]   # N m, assumed: ~1 % of the torque limits
    width: 0.01                                   # rad/s, assumed
