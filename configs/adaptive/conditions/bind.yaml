# The binding funnel of the constrained study (configs/constrained/conditions/bind.yaml): 0.2 rad -> 1 mrad at 2/s.
extends: ../../constrained/conditions/bind.yaml
