extends: [../../../../configs/constrained/conditions/bind.yaml, ../../../../configs/constrained/tuned/methods/ppc.yaml]
name: tuned_bind_ppc
