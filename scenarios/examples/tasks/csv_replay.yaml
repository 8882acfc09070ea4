extends: ../../../configs/article.yaml
name: csv_replay
description: >
  The replay of a recorded motion: recorded_motion.csv holds a pick-and-place sampled at 50 Hz and quantised to
  1e-4 rad (an encoder's resolution). Through the samples the quantisation steps become acceleration noise of
  ~0.1 rad/s^2; smoothing: 3.0e-5 rad (the RMS of a 1e-4 rad quantisation, 1e-4 / sqrt(12)) fits a smoothing spline
  instead, and validate prints its residual (docs/tasks.md). Set trajectory.smoothing=0 to interpolate through
  every sample.
duration: 9.9
trajectory:
  kind: file
  path: recorded_motion.csv      # time, then q1..q7 (rad); relative to this file
  smoothing: 3.0e-5
