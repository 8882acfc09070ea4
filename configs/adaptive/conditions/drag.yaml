# The article's Fig. 5 drag (scenarios/paper/fig5_drag.yaml): the flange drags a 10 kg object, mu = 1, in [4.5, 14] s.
extends: nominal.yaml
disturbances:
  - {kind: drag, mass: 10.0, mu: 1.0, v_eps: 0.01, ramp: 0.0, start: 4.5, end: 14.0}
