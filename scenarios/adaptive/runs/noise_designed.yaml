extends: [../../../configs/adaptive/conditions/noise.yaml, ../../../configs/adaptive/methods/designed.yaml]
name: noise_designed
