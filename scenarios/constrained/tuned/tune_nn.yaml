# The tuned constrained study (docs/rivals.md section 7): the unconstrained NN baseline (hand-matched: k1 = 4.7, k2 = 30, the article's W_bar), tuned by
# `tvblf tune scenarios/constrained/tuned/tune_nn.yaml --jobs 2` with the budget, sampler, seed, objective and
# constraints that every law of the study gets; each gain ranges over two decades centred on its hand-matched value.
description: nn tuned for accuracy in the binding funnel under the drag and the sensor noise
scenario: [../runs/bind_nn.yaml, ../runs/drag_nn.yaml, ../runs/noise_nn.yaml]
space:
  controller.k1: loguniform(0.47, 47)
  controller.k2: loguniform(3, 300)
  controller.w_bar: "loguniform(0.1, 10) * [100.0, 250.0, 80.0, 10.0, 5.0, 5.0, 5.0]"
objective: {minimize: rms_e1, joints: max, after: 2.0, conditions: max}
constraints: ["min_margin > 0", "max sat_fraction <= 0.05"]
trials: 100
batch: 8
sampler: {kind: tpe, seed: 0, startup: 10}
quick: {trials: 4, overrides: {duration: 6.0}}
