# Tune a CBF safety filter (cbf) over computed torque in the binding funnel: the filter's class-K gains and the
# nominal law's gains together; a trial must keep the funnel (`tvblf tune scenarios/examples/tune/cbf.yaml`,
# docs/tuning.md, docs/canon.md).
scenario: ../../adaptive/runs/bind_cbf.yaml
overrides: {duration: 10.0}
space:
  controller.alpha1: loguniform(2, 200)
  controller.alpha2: loguniform(2, 200)
  controller.nominal_params.kp: loguniform(25, 2500)
  controller.nominal_params.kd: loguniform(5, 200)
objective: {minimize: rms_e1, joints: max, after: 2.0}
constraints: ["min_margin > 0", "max sat_fraction <= 0.01"]
trials: 40
sampler: {kind: tpe, seed: 0}
quick: {trials: 4, overrides: {duration: 3.0}}
