extends: [../../../configs/adaptive/conditions/bind.yaml, ../../../configs/adaptive/methods/designed.yaml]
name: bind_designed
