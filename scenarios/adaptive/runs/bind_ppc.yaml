extends: [../../../configs/adaptive/conditions/bind.yaml, ../../../configs/adaptive/methods/ppc.yaml]
name: bind_ppc
