extends: [../../../configs/adaptive/conditions/noise.yaml, ../../../configs/adaptive/methods/ppc.yaml]
name: noise_ppc
