# A 5 kg payload picked up at the flange at t = 3 s (a point mass; no law is told): the adaptive laws' classical test.
extends: nominal.yaml
disturbances:
  - {kind: payload, mass: 5.0, start: 3.0}
