extends: [../../../configs/adaptive/conditions/bind.yaml, ../../../configs/adaptive/methods/cbf.yaml]
name: bind_cbf
