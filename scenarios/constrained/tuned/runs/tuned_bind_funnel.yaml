extends: [../../../../configs/constrained/conditions/bind.yaml, ../methods/funnel.yaml]
name: tuned_bind_funnel
