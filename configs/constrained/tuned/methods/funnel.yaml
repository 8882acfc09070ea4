# funnel tuned for the study: the best feasible trial (73 of 100) of
# `tvblf tune scenarios/constrained/tuned/tune_funnel.yaml --jobs 2` (rms_e1 = 0.000160384;
# constraints min_margin > 0, max sat_fraction <= 0.05); the other gains are the hand-matched preset's.
extends: ../../methods/funnel.yaml
controller:
  kind: funnel
  lambda0: 398.3011580841188
  gain: [1126.0175198938862, 2815.0437997347153, 900.8140159151089, 112.60175198938862, 56.30087599469431, 56.30087599469431, 56.30087599469431]
