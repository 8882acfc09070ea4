extends: ../../configs/article.yaml
name: jitter
description: >
  Fig. 1's tracking task with the control period fluctuating as in the article's Gazebo runs, whose real-time factor
  varied in (0.92, 0.97): a controller running on wall-clock time then updates every 0.92-0.97 ms of simulated time.
  Each hold is drawn uniformly from the whole numbers of 20 us physics steps in that band (46, 47 or 48); the law's
  dt is the time since its previous update. The 20 us physics step is what makes the band representable; the
  nominal control period stays the article's 1 ms.
duration: 20.0
seed: 0
simulation:
  timestep: 2.0e-5
  control_period: 1.0e-3
  log_every: 50          # one row per nominal control period (1 ms)
disturbances:
  - kind: timing_jitter
    scale: [0.92, 0.97]   # the article's real-time-factor band
