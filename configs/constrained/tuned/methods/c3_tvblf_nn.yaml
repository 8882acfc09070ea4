# tvblf_nn tuned for C3: the best feasible trial (50 of 60) of
# `tvblf tune scenarios/constrained/tuned/tune_c3_tvblf_nn.yaml --jobs 2` (tv_tau = 9267.75;
# constraints max rms_e1 < 0.005, min_margin > 0); the other gains are the hand-matched preset's.
extends: ../../methods/tvblf_nn.yaml
controller:
  kind: tvblf_nn
  k1: 20.604439668365714
  k2: 30.64207332697036
  w_bar: [11.164233284124316, 27.91058321031079, 8.931386627299453, 1.1164233284124316, 0.5582116642062158, 0.5582116642062158, 0.5582116642062158]
