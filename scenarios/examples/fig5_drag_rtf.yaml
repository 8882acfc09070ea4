extends: ../paper/fig5_drag.yaml
name: fig5_drag_rtf
description: >
  The article's drag experiment (scenarios/paper/fig5_drag.yaml) with its Gazebo timing as well: the real-time
  factor fluctuated in (0.92, 0.97), so a controller on wall-clock time updated every 0.92-0.97 ms of simulated
  time. Physics at 20 us so that the band holds whole steps (46-48 per update); the law's nominal period stays 1 ms.
seed: 0
simulation:
  timestep: 2.0e-5
  control_period: 1.0e-3
  log_every: 50          # one row per nominal control period (1 ms)
disturbances:
  - kind: drag
    mass: 10.0
    mu: 1.0
    v_eps: 0.01
    ramp: 0.0
    start: 4.5
    end: 14.0
  - kind: timing_jitter
    scale: [0.92, 0.97]
