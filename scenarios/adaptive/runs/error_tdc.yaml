extends: [../../../configs/adaptive/conditions/error.yaml, ../../../configs/adaptive/methods/tdc.yaml]
name: error_tdc
