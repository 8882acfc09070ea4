extends: [../../../configs/adaptive/conditions/error.yaml, ../../../configs/adaptive/methods/cbf.yaml]
name: error_cbf
