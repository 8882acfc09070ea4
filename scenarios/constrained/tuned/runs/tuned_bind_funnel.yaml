extends: [../../../../configs/constrained/conditions/bind.yaml, ../../../../configs/constrained/tuned/methods/funnel.yaml]
name: tuned_bind_funnel
