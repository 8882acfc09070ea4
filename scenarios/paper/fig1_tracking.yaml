extends: ../../configs/article.yaml
name: fig1_tracking
description: >
  Article Fig. 1: all seven joints track theta_d = sin t for 20 s under the TVBLF neural-network law with the
  article's gains, inside the affine time-varying envelope. The arm starts on the reference (theta = 0,
  dtheta = 1 rad/s), as in the article's Simulink run.
duration: 20.0
simulation:
  timestep: 0.001
