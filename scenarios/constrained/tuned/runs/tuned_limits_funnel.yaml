extends: [../../../../configs/constrained/conditions/limits.yaml, ../methods/funnel.yaml]
name: tuned_limits_funnel
