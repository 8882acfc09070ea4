# Tune prescribed performance control (ppc) in the binding funnel with sensor noise, robustly: the gains must keep
# the funnel under both conditions, the worse condition's error counts (`tvblf tune scenarios/examples/tune/ppc.yaml`).
scenario: [../../constrained/runs/bind_ppc.yaml, ../../constrained/runs/noise_ppc.yaml]
overrides: {duration: 10.0}
space:
  controller.k1: loguniform(0.025, 2.5)
  controller.k2: "loguniform(0.1, 10) * [868.5, 2171.25, 694.8, 86.85, 43.425, 43.425, 43.425]"
objective: {minimize: rms_e1, joints: max, after: 2.0, conditions: max}
constraints: ["min_margin > 0", "max sat_fraction <= 0.05"]
trials: 40
sampler: {kind: tpe, seed: 0}
quick: {trials: 4, overrides: {duration: 3.0}}
