# Monte Carlo over an unknown payload: 50 masses drawn uniformly in [5, 15] kg, carried at the flange for the
# whole Fig. 1 run (the arm's inertia, Coriolis and gravity change; the controller is not told).
#   tvblf sweep scenarios/examples/payload_mc_sweep.yaml       # 50 runs, outputs/sweeps/payload_mc_sweep/
#   tvblf plot outputs/sweeps/payload_mc_sweep                 # histogram of each metric, metric vs mass
scenario: ../paper/fig1_tracking.yaml
description: Fig. 1 task with a payload of uniform(5, 15) kg at the flange
overrides:                 # applied to every run, like `tvblf run` overrides
  disturbances: [{kind: payload, mass: 10.0, start: 0.0}]
axes:
  disturbances.0.mass: uniform(5, 15)
samples: 50
seed: 1
