# The unconstrained NN baseline with the same designed network (scenarios/learning/designed_nn.yaml).
controller:
  kind: nn
  k1: 4.7
  rbf:
    centers: {kind: orbit, nodes: 16}
    width: {rule: spacing}
    inputs: [q, dq]
    gamma: 500.0
    sigma: 1.0e-4
