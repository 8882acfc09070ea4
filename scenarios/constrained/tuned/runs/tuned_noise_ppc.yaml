extends: [../../../../configs/constrained/conditions/noise.yaml, ../methods/ppc.yaml]
name: tuned_noise_ppc
