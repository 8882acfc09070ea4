extends: ../../configs/article.yaml
name: fig2_unconstrained
description: >
  Article Fig. 2: the "unconstrained neural network control" baseline (controller kind nn): the article's law with
  the barrier Lyapunov function replaced by V1 = e1^2/2, so alpha = dq_d - k1 e1 and the barrier term A becomes e1;
  the same W_bar, RBF network, adaptive law, K2, k3 and lambda. The article says the baseline's parameters were
  re-tuned to "similar accuracy" without giving them. Choice, by measurement: the TVBLF law's position gain is
  k1 + s(t) with s in [0.707, 0.772] on this envelope, the baseline's only k1. Sweeping k1 over 4, 4.5, 4.6, 4.7,
  4.75, 4.8, 5 (everything else fixed), the RMS |e1| for t >= 1 s relative to fig1_tracking was 1.157, 1.039, 1.018,
  0.998, 0.989, 0.979, 0.943 on every joint; k1 = 4.7 matches it to 0.2 % on all seven joints. Same start, reference
  and envelope as Fig. 1 (the envelope is only logged: this law does not use it).
duration: 20.0
simulation:
  timestep: 0.001
controller:
  kind: nn
  w_bar: [100.0, 250.0, 80.0, 10.0, 5.0, 5.0, 5.0]
  k1: 4.7                    # re-tuned: the article's 4 plus the mean of the TVBLF law's s(t) (see description)
  k2: 30.0
  k3: 0.5
  lam: 5.0
  sat_width: 1.0
  rbf:
    centers:
      - [-1.5, -1.0, -0.5, 0.0, 0.5, 1.0, 1.5]
      - [-1.5, -1.0, -0.5, 0.0, 0.5, 1.0, 1.5]
      - [-1.5, -1.0, -0.5, 0.0, 0.5, 1.0, 1.5]
    width: 0.4
    gamma: 5.0
    sigma: 0.01
    initial_weight: 0.0
    inputs: [q, dq, ddq]
