extends: [../../../../configs/constrained/conditions/limits.yaml, ../methods/ppc.yaml]
name: tuned_limits_ppc
