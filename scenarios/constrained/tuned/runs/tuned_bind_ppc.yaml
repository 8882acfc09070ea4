extends: [../../../../configs/constrained/conditions/bind.yaml, ../methods/ppc.yaml]
name: tuned_bind_ppc
