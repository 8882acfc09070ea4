# nn tuned for C3: the best feasible trial (25 of 60) of
# `tvblf tune scenarios/constrained/tuned/tune_c3_nn.yaml --jobs 2` (tv_tau = 11970.1;
# constraints max rms_e1 < 0.005, min_margin > 0); the other gains are the hand-matched preset's.
extends: ../../methods/nn.yaml
controller:
  kind: nn
  k1: 25.35741368228291
  k2: 40.14220683790805
  w_bar: [11.144700312584309, 27.86175078146077, 8.915760250067446, 1.1144700312584308, 0.5572350156292154, 0.5572350156292154, 0.5572350156292154]
