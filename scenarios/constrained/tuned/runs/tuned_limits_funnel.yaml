extends: [../../../../configs/constrained/conditions/limits.yaml, ../../../../configs/constrained/tuned/methods/funnel.yaml]
name: tuned_limits_funnel
