# The binding funnel with noisy joint sensors (configs/constrained/conditions/noise.yaml): 5e-5 rad, 5e-3 rad/s.
extends: ../../constrained/conditions/noise.yaml
