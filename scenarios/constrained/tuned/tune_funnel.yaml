# The tuned constrained study (docs/rivals.md section 7): funnel control (hand-matched: lambda0 = 40/s, gain = the article's velocity gain), tuned by
# `tvblf tune scenarios/constrained/tuned/tune_funnel.yaml --jobs 2` with the budget, sampler, seed, objective and
# constraints that every law of the study gets; each gain ranges over two decades centred on its hand-matched value.
description: funnel tuned for accuracy in the binding funnel under the drag and the sensor noise
scenario: [../runs/bind_funnel.yaml, ../runs/drag_funnel.yaml, ../runs/noise_funnel.yaml]
space:
  controller.lambda0: loguniform(4, 400)
  controller.gain: "loguniform(0.1, 10) * [3474.0, 8685.0, 2779.2, 347.4, 173.7, 173.7, 173.7]"
objective: {minimize: rms_e1, joints: max, after: 2.0, conditions: max}
constraints: ["min_margin > 0", "max sat_fraction <= 0.05"]
trials: 100
batch: 8
sampler: {kind: tpe, seed: 0, startup: 10}
quick: {trials: 4, overrides: {duration: 6.0}}
