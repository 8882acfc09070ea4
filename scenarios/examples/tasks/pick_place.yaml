extends: ../../../configs/article.yaml
name: pick_place
description: >
  A pick-and-place on the iiwa14 in joint space: from a home pose over the pick pose, down, a 0.5 s dwell (the
  grasp), up, across to the place pose, down, a 0.5 s dwell (the release), up and home. Rest-to-rest at every
  point (minimum-jerk quintics; docs/tasks.md), the article's law and envelope. Run it under another law with
  controller={kind: computed_torque, kp: 400.0, kd: 40.0} or the ppc of configs/constrained/methods/ppc.yaml.
duration: 10.0
trajectory:
  kind: waypoints
  points:                                      # rad, joints 1..7
    - [0.0, 0.3, 0.0, -1.2, 0.0, 0.6, 0.0]      # home
    - [0.6, 0.5, 0.0, -1.1, 0.0, 0.9, 0.0]      # over the pick
    - [0.6, 0.7, 0.0, -1.0, 0.0, 1.1, 0.0]      # pick
    - [0.6, 0.5, 0.0, -1.1, 0.0, 0.9, 0.0]      # over the pick
    - [-0.6, 0.5, 0.0, -1.1, 0.0, 0.9, 0.0]     # over the place
    - [-0.6, 0.7, 0.0, -1.0, 0.0, 1.1, 0.0]     # place
    - [-0.6, 0.5, 0.0, -1.1, 0.0, 0.9, 0.0]     # over the place
    - [0.0, 0.3, 0.0, -1.2, 0.0, 0.6, 0.0]      # home
  times: [0.0, 1.5, 2.5, 3.5, 5.5, 6.5, 7.5, 9.0]   # arrival times (s)
  dwell: [0.0, 0.0, 0.5, 0.0, 0.0, 0.5, 0.0, 0.0]   # hold the pick and the place 0.5 s (out of the next move)
