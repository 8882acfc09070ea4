extends: ../../configs/article.yaml
name: delay
description: >
  Fig. 1's tracking task with the controller seeing the joint state two control periods (2 ms) late, as over a
  fieldbus and a separate control computer; the reference and the clock are current. The article's high-gain
  loop (K2 W_bar / W up to ~1e3 1/s, derivation notes 5.1) is sensitive to this.
duration: 20.0
disturbances:
  - kind: delay
    periods: 2
