# Tune time-delay control (tdc) under sensor noise, where its estimate (the previous step's torque and measured
# acceleration) is most exposed: the error dynamics' gains and the scale on W_bar, at no more torque chattering
# than its defaults give (their worst joint's hf_tau is 1.8 (N m)^2 over 3 s of this run)
# (`tvblf tune scenarios/examples/tune/tdc.yaml`, docs/tuning.md, docs/canon.md).
scenario: ../../adaptive/runs/noise_tdc.yaml
overrides: {duration: 10.0}
space:
  controller.kp: loguniform(10, 1000)
  controller.kd: loguniform(2, 100)
  controller.w_bar_scale: loguniform(0.1, 1.0)
objective: {minimize: rms_e1, joints: max, after: 2.0}
constraints: ["max hf_tau < 2.0", "max sat_fraction <= 0.01"]
trials: 40
sampler: {kind: tpe, seed: 0}
quick: {trials: 4, overrides: {duration: 3.0}}
