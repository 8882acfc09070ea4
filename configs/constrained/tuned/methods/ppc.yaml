# ppc tuned for the study: the best feasible trial (88 of 100) of
# `tvblf tune scenarios/constrained/tuned/tune_ppc.yaml --jobs 2` (rms_e1 = 0.000209369;
# constraints min_margin > 0, max sat_fraction <= 0.05); the other gains are the hand-matched preset's.
extends: ../../methods/ppc.yaml
controller:
  kind: ppc
  k1: 0.8435497292812711
  k2: [101.81984825028253, 254.54962062570632, 81.45587860022601, 10.181984825028252, 5.090992412514126, 5.090992412514126, 5.090992412514126]
