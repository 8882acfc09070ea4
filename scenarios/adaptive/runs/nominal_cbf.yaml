extends: [../../../configs/adaptive/conditions/nominal.yaml, ../../../configs/adaptive/methods/cbf.yaml]
name: nominal_cbf
