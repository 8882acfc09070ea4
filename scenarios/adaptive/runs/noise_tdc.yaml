extends: [../../../configs/adaptive/conditions/noise.yaml, ../../../configs/adaptive/methods/tdc.yaml]
name: noise_tdc
