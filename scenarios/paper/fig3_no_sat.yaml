extends: ../../configs/article.yaml
name: fig3_no_sat
description: >
  Article Fig. 3 (the text's "Figure 3"; its caption says "Drag process in Gazebo", erratum 12): the Fig. 1
  experiment with the saturation robust term removed, i.e. eq. 12 instead of eq. 13 (k3 = 0). Everything else is
  the article's: compare with fig1_tracking using `tvblf compare`.
duration: 20.0
simulation:
  timestep: 0.001
controller:
  k3: 0.0
