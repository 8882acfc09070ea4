extends: [../../../../configs/constrained/conditions/noise.yaml, ../../../../configs/constrained/tuned/methods/funnel.yaml]
name: tuned_noise_funnel
