extends: delay.yaml
name: delay_nn
description: >
  scenarios/examples/delay.yaml under the unconstrained NN baseline (kind nn) with the gains of
  scenarios/paper/fig2_unconstrained.yaml (the article's, k1 re-tuned to 4.7 to match Fig. 1's accuracy).
controller:
  kind: nn
  k1: 4.7
  k2: 30.0
  k3: 0.5
  lam: 5.0
  sat_width: 1.0
