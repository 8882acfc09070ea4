extends: ../../configs/article.yaml
name: acceleration
description: >
  A real arm has no exact acceleration: the network's ddq input is the measured velocity differenced over each
  1 ms control period and low-passed at 20 Hz, with the sensor noise of noise.yaml on theta and dtheta.
duration: 20.0
seed: 0
disturbances:
  - kind: sensor_noise
    q_std: 5.0e-5      # rad, assumed (as noise.yaml)
    dq_std: 5.0e-3     # rad/s, assumed
  - kind: acceleration
    source: filtered
    cutoff: 20.0       # Hz, assumed: passes the 0.16 Hz reference, cuts the differenced noise by ~4x in std
