extends: [../../../../configs/constrained/conditions/noise.yaml, ../../../../configs/constrained/tuned/methods/ppc.yaml]
name: tuned_noise_ppc
