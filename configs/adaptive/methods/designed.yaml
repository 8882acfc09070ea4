# The article's law with the designed network of the learning study (scenarios/learning/designed.yaml).
controller:
  kind: tvblf_nn
  rbf:
    centers: {kind: orbit, nodes: 16}
    width: {rule: spacing}
    inputs: [q, dq]
    gamma: 500.0
    sigma: 1.0e-4
