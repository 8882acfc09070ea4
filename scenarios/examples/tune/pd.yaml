# Tune PD control with gravity compensation (pd): one factor on each gain vector, the gains' shape kept
# (`tvblf tune scenarios/examples/tune/pd.yaml`, docs/tuning.md).
scenario: ../pd.yaml
overrides: {duration: 10.0}
space:
  controller.kp: "loguniform(0.1, 10) * [2000.0, 3000.0, 1500.0, 1500.0, 500.0, 400.0, 400.0]"
  controller.kd: "loguniform(0.1, 10) * [200.0, 300.0, 150.0, 150.0, 50.0, 40.0, 40.0]"
objective: {minimize: rms_e1, joints: max, after: 2.0}
constraints: ["max peak_tau < 300"]
trials: 40
sampler: {kind: tpe, seed: 0}
quick: {trials: 4, overrides: {duration: 3.0}}
