# The article's own wide envelope (where its chattering claim C3 is made) with the sensor noise of the study's
# noise condition (configs/constrained/conditions/noise.yaml): the condition of the C3 tunes.
extends: ../../conditions/wide.yaml
seed: 0
disturbances:
  - {kind: sensor_noise, q_std: 5.0e-5, dq_std: 5.0e-3}
