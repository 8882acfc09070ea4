extends: [../../../../configs/constrained/conditions/noise.yaml, ../methods/funnel.yaml]
name: tuned_noise_funnel
