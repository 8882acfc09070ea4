# Claim C3 of the article, tuned for (docs/rivals.md section 7): nn tuned for the least torque chattering at the
# accuracy of Fig. 1 (max |e1| RMS below 5 mrad on every joint after 1 s), in the article's wide envelope with sensor
# noise. The same space, budget, sampler and seed for tvblf_nn and nn:
# `tvblf tune scenarios/constrained/tuned/tune_c3_nn.yaml --jobs 2`.
description: nn tuned for the least torque variation at Fig. 1's accuracy, wide envelope, sensor noise
scenario: runs/wide_noise_nn.yaml
space:
  controller.k1: loguniform(0.4, 40)
  controller.k2: loguniform(3, 300)
  controller.w_bar: "loguniform(0.1, 10) * [100.0, 250.0, 80.0, 10.0, 5.0, 5.0, 5.0]"
objective: {minimize: tv_tau, joints: max, after: 1.0}
constraints: ["max rms_e1 < 0.005", "min_margin > 0"]
trials: 60
batch: 8
sampler: {kind: tpe, seed: 0, startup: 10}
quick: {trials: 4, overrides: {duration: 4.0}}
