extends: [../../../configs/adaptive/conditions/nominal.yaml, ../../../configs/adaptive/methods/tdc.yaml]
name: nominal_tdc
