# Prescribed performance control with the constrained study's settings (configs/constrained/methods/ppc.yaml).
extends: ../../constrained/methods/ppc.yaml
