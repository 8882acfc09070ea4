extends: [../../../configs/adaptive/conditions/nominal.yaml, ../../../configs/adaptive/methods/designed.yaml]
name: nominal_designed
