extends: ../../configs/article.yaml
name: noise
description: >
  Fig. 1's tracking task with noisy joint sensors: Gaussian noise of 5e-5 rad on every measured theta and 5e-3 rad/s
  on every measured dtheta, drawn afresh at each 1 ms control update from the scenario's seed. The values are
  assumed (no source gives the iiwa's sensor noise): 5e-5 rad is about 1/20 of a 1e-3 rad tracking error, and
  5e-3 rad/s is what differencing such a position at 1 kHz would leave after light filtering. The network's ddq input
  stays the simulator's (see acceleration.yaml for a measured one).
duration: 20.0
seed: 0
disturbances:
  - kind: sensor_noise
    q_std: 5.0e-5      # rad, assumed
    dq_std: 5.0e-3     # rad/s, assumed
