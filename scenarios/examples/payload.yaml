extends: ../../configs/article.yaml
name: payload
description: >
  Fig. 1's tracking task while the flange carries a 5 kg payload during t in [4.5, 14] s: a 0.15 m cube whose centre
  of mass sits 0.08 m beyond the flange (inertia of a solid cube, m a^2 / 6 = 0.019 kg m^2 about each axis). The
  arm's inertia, Coriolis and gravity terms change at the window edges; the law is not told.
duration: 20.0
disturbances:
  - kind: payload
    mass: 5.0
    com: [0.0, 0.0, 0.08]
    inertia: [0.019, 0.019, 0.019]
    start: 4.5
    end: 14.0
