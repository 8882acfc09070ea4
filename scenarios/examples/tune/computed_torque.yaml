# Tune computed-torque control (computed_torque) with a 10 % mass error in its model, by random search
# (`tvblf tune scenarios/examples/tune/computed_torque.yaml`, docs/tuning.md).
scenario: ../computed_torque_wrong_model.yaml
overrides: {duration: 10.0}
space:
  controller.kp: loguniform(25, 2500)
  controller.kd: loguniform(5, 200)
objective: {minimize: rms_e1, joints: mean, after: 2.0}
constraints: ["max tv_tau < 1000"]
trials: 40
sampler: {kind: random, seed: 0}
quick: {trials: 4, overrides: {duration: 3.0}}
