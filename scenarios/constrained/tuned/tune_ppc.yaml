# The tuned constrained study (docs/rivals.md section 7): prescribed performance control (hand-matched: k1 = 0.25 rad/s, k2 = the article's velocity gain / 4), tuned by
# `tvblf tune scenarios/constrained/tuned/tune_ppc.yaml --jobs 2` with the budget, sampler, seed, objective and
# constraints that every law of the study gets; each gain ranges over two decades centred on its hand-matched value.
description: ppc tuned for accuracy in the binding funnel under the drag and the sensor noise
scenario: [../runs/bind_ppc.yaml, ../runs/drag_ppc.yaml, ../runs/noise_ppc.yaml]
space:
  controller.k1: loguniform(0.025, 2.5)
  controller.k2: "loguniform(0.1, 10) * [868.5, 2171.25, 694.8, 86.85, 43.425, 43.425, 43.425]"
objective: {minimize: rms_e1, joints: max, after: 2.0, conditions: max}
constraints: ["min_margin > 0", "max sat_fraction <= 0.05"]
trials: 100
batch: 8
sampler: {kind: tpe, seed: 0, startup: 10}
quick: {trials: 4, overrides: {duration: 6.0}}
