# The rest-to-rest task of issue 25 (the trajectory of scenarios/examples/tasks/pick_place.yaml, copied so that the
# study does not change when the example does): from home over the pick, down, a 0.5 s dwell (the grasp), up,
# across, down, a 0.5 s dwell (the release), up, home; minimum-jerk quintics, at rest at every point; 10 s with a
# 1 s final hold at home. A 5 kg point payload at the flange from the arrival at the pick (2.5 s) to the arrival at
# the place (6.5 s): picked up and put down at rest; no law is told. The article's wide envelope.
extends: ../../article.yaml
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
disturbances:
  - {kind: payload, mass: 5.0, start: 2.5, end: 6.5}
