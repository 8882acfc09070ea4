extends: [../../../../configs/constrained/conditions/limits.yaml, ../../../../configs/constrained/tuned/methods/ppc.yaml]
name: tuned_limits_ppc
