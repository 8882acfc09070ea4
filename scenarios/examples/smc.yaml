extends: ../../configs/article.yaml
name: smc
description: >
  Sliding-mode control on the Fig. 1 reference: model-based equivalent control (perfect model) plus K sat(s/phi)
  with a boundary layer phi = 0.05 rad/s on s = de1 + 10 e1. See smc_sign.yaml for phi = 0 (the sign function).
duration: 20.0
controller:
  kind: smc
  lam: 10.0                                   # 1/s
  k: [20.0, 20.0, 10.0, 10.0, 5.0, 2.0, 2.0]  # N m
  boundary_layer: 0.05                        # rad/s
  model_error: {mass_scale: 1.0, armature: plant}
