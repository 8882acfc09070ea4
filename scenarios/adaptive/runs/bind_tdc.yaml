extends: [../../../configs/adaptive/conditions/bind.yaml, ../../../configs/adaptive/methods/tdc.yaml]
name: bind_tdc
