extends: [../../../configs/adaptive/conditions/noise.yaml, ../../../configs/adaptive/methods/cbf.yaml]
name: noise_cbf
