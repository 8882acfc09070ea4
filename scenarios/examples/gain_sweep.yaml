# A 3 x 3 grid of the TVBLF-NN gains k1 (virtual control) and k2 (velocity-error feedback) over the article's
# Fig. 1 task: the sensitivity study behind the article's "gains chosen through many simulation experiments".
#   tvblf sweep scenarios/examples/gain_sweep.yaml            # 9 runs on all cores, outputs/sweeps/gain_sweep/
#   tvblf plot outputs/sweeps/gain_sweep                       # one heat map per metric
scenario: ../paper/fig1_tracking.yaml
description: TVBLF-NN gains k1 x k2 on the Fig. 1 task (20 s each)
axes:
  controller.k1: [2.0, 4.0, 8.0]     # the article: 4
  controller.k2: [10.0, 30.0, 90.0]  # the article: 30
