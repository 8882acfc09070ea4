# Tune the unconstrained NN baseline (nn) for accuracy against torque chattering: a Pareto front of
# max-joint RMS error and torque total variation (`tvblf tune scenarios/examples/tune/nn.yaml`, docs/tuning.md).
scenario: ../nn.yaml
overrides: {duration: 10.0}
space:
  controller.k1: loguniform(0.47, 47)
  controller.k2: loguniform(3, 300)
objective: {minimize: [rms_e1, tv_tau], joints: max, after: 2.0}
constraints: ["max peak_tau < 300"]
trials: 40
sampler: {kind: tpe, seed: 0}
quick: {trials: 4, overrides: {duration: 3.0}}
