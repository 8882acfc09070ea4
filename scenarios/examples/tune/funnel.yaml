# Tune funnel control (funnel) in the binding funnel during the Fig. 5 drag with CMA-ES
# (`tvblf tune scenarios/examples/tune/funnel.yaml`, docs/tuning.md).
scenario: ../../constrained/runs/drag_funnel.yaml
overrides: {duration: 10.0}
space:
  controller.lambda0: loguniform(4, 400)
  controller.gain: "loguniform(0.1, 10) * [3474.0, 8685.0, 2779.2, 347.4, 173.7, 173.7, 173.7]"
objective: {minimize: rms_e1, joints: max, after: 2.0}
constraints: ["min_margin > 0"]
trials: 40
sampler: {kind: cmaes, seed: 0, startup: 4}
quick: {trials: 4, overrides: {duration: 6.0}}
