# Tune Slotine-Li adaptive computed torque (slotine_li) for the classical adaptive test: a 5 kg payload picked up
# at 3 s, with the controller's model 20 % light as well; the error after the pickup counts, the torque must stay
# inside the drives' range (`tvblf tune scenarios/examples/tune/slotine_li.yaml`, docs/tuning.md, docs/canon.md).
scenario: ../../adaptive/runs/payload_slotine_li.yaml
overrides: {duration: 10.0, controller.model_error: {mass_scale: 0.8}}
space:
  controller.lam: loguniform(1, 30)
  controller.kd: loguniform(4, 400)
  controller.gamma.mass: loguniform(10, 2000)
  controller.gamma.inertia: loguniform(0.1, 20)
objective: {minimize: rms_e1, joints: max, after: 3.0}
constraints: ["max sat_fraction <= 0.01"]
trials: 40
sampler: {kind: tpe, seed: 0}
quick: {trials: 4, overrides: {duration: 4.0}}
