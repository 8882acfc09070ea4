extends: ../../configs/article.yaml
name: nn
description: >
  The unconstrained NN baseline (kind nn) at the article's printed gains (k1 = 4, K2 = 30, k3 = 0.5), untuned,
  on the Fig. 1 reference. scenarios/paper/fig2_unconstrained.yaml is the same law re-tuned to Fig. 1's accuracy.
duration: 20.0
controller:
  kind: nn
  k1: 4.0
  k2: 30.0
  k3: 0.5
  lam: 5.0
  sat_width: 1.0
