# The tuned constrained study (docs/rivals.md section 7): the article's law (hand-matched: k1 = 4, k2 = 30, the article's W_bar), tuned by
# `tvblf tune scenarios/constrained/tuned/tune_tvblf_nn.yaml --jobs 2` with the budget, sampler, seed, objective and
# constraints that every law of the study gets; each gain ranges over two decades centred on its hand-matched value.
description: tvblf_nn tuned for accuracy in the binding funnel under the drag and the sensor noise
scenario: [../runs/bind_tvblf_nn.yaml, ../runs/drag_tvblf_nn.yaml, ../runs/noise_tvblf_nn.yaml]
space:
  controller.k1: loguniform(0.4, 40)
  controller.k2: loguniform(3, 300)
  controller.w_bar: "loguniform(0.1, 10) * [100.0, 250.0, 80.0, 10.0, 5.0, 5.0, 5.0]"
objective: {minimize: rms_e1, joints: max, after: 2.0, conditions: max}
constraints: ["min_margin > 0", "max sat_fraction <= 0.05"]
trials: 100
batch: 8
sampler: {kind: tpe, seed: 0, startup: 10}
quick: {trials: 4, overrides: {duration: 6.0}}
