# tvblf_nn tuned for the study: the best feasible trial (97 of 100) of
# `tvblf tune scenarios/constrained/tuned/tune_tvblf_nn.yaml --jobs 2` (rms_e1 = 0.0001509;
# constraints min_margin > 0, max sat_fraction <= 0.05); the other gains are the hand-matched preset's.
extends: ../../methods/tvblf_nn.yaml
controller:
  kind: tvblf_nn
  k1: 14.058095386059176
  k2: 6.277565089726839
  w_bar: [55.06148790020732, 137.6537197505183, 44.049190320165856, 5.506148790020732, 2.753074395010366, 2.753074395010366, 2.753074395010366]
