extends: [../../../configs/adaptive/conditions/bind.yaml, ../../../configs/adaptive/methods/nn.yaml]
name: bind_nn
