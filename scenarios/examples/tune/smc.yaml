# Tune sliding-mode control (smc): the surface's slope, the switching gain's scale and the boundary layer, picked
# from a few widths (`tvblf tune scenarios/examples/tune/smc.yaml`, docs/tuning.md).
scenario: ../smc.yaml
overrides: {duration: 10.0}
space:
  controller.lam: loguniform(1, 100)
  controller.k: "loguniform(0.1, 10) * [20.0, 20.0, 10.0, 10.0, 5.0, 2.0, 2.0]"
  controller.boundary_layer: choice(0.01, 0.05, 0.2)
objective: {minimize: rms_e1, joints: max, after: 2.0}
constraints: ["max zcr_dde1 < 100"]
trials: 40
sampler: {kind: tpe, seed: 0}
quick: {trials: 4, overrides: {duration: 3.0}}
