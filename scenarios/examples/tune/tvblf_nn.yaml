# Tune the article's law (tvblf_nn) on Fig. 1 for accuracy: `tvblf tune scenarios/examples/tune/tvblf_nn.yaml`.
# The ranges are those `tvblf model iiwa14 --along scenarios/paper/fig1_tracking.yaml` suggests, around the article's
# printed gains. docs/tuning.md explains every key.
scenario: ../../paper/fig1_tracking.yaml
overrides: {duration: 10.0}
space:
  controller.k1: loguniform(0.4, 40)
  controller.k2: loguniform(3, 300)
  controller.w_bar: "loguniform(0.1, 10) * [100.0, 250.0, 80.0, 10.0, 5.0, 5.0, 5.0]"
objective: {minimize: rms_e1, joints: max, after: 2.0}
constraints: ["min_margin > 0", "max sat_fraction <= 0.01"]
trials: 40
sampler: {kind: tpe, seed: 0}
quick: {trials: 4, overrides: {duration: 3.0}}
