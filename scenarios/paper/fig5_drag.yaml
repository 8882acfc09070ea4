extends: ../../configs/article.yaml
name: fig5_drag
description: >
  Article Fig. 5 (the Gazebo drag experiment): while all seven joints track theta_d = sin t under the TVBLF
  neural-network law, the flange drags a 10 kg object over a surface during t in [4.5, 14] s. The friction
  coefficient is not printed in the article; we take mu = 1.0, the default surface friction of Gazebo's contact model
  (SDF <surface><friction><ode><mu> defaults to 1), which the authors' Gazebo scene used unless they changed it.
  The reaction, -mu m g v_h / sqrt(|v_h|^2 + v_eps^2) (98.1 N against the flange's horizontal velocity), acts as a
  step at the window edges. The run lasts 20 s so that the recovery after the drag is visible. The article's
  real-time-factor fluctuation is in scenarios/examples/fig5_drag_rtf.yaml (it needs a finer physics step).
duration: 20.0
simulation:
  timestep: 0.001
disturbances:
  - kind: drag
    mass: 10.0          # the article's drag object
    mu: 1.0             # not printed; Gazebo's (SDF) default surface friction coefficient
    v_eps: 0.01         # m/s: the smooth Coulomb law is within 0.5 % of mu m g above 0.1 m/s
    ramp: 0.0           # a step at 4.5 s and at 14 s
    start: 4.5
    end: 14.0
