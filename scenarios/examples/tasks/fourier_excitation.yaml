extends: ../../../configs/article.yaml
name: fourier_excitation
description: >
  An excitation trajectory for identification (Swevers et al. 1997): on every joint a finite Fourier series of
  five harmonics of w_f = 2 pi / 10 s, different coefficients per joint, so that the motion excites the whole
  regressor. The coefficients are velocity amplitudes (rad/s); docs/tasks.md gives the formula.
duration: 20.0
trajectory:
  kind: fourier
  base_frequency: 0.6283185307179586     # 2 pi / 10 s
  a:                                      # rad/s, one row per joint, harmonics 1..5
    - [0.30, -0.10, 0.08, 0.04, -0.02]
    - [0.20, 0.12, -0.06, 0.03, 0.02]
    - [-0.25, 0.10, 0.05, -0.04, 0.03]
    - [0.30, -0.15, 0.06, 0.05, -0.03]
    - [0.35, 0.10, -0.08, 0.04, 0.02]
    - [-0.30, 0.12, 0.07, -0.05, 0.03]
    - [0.40, -0.12, 0.09, 0.05, -0.04]
  b:
    - [0.00, 0.05, -0.03, 0.02, 0.01]
    - [0.10, -0.04, 0.03, -0.02, 0.01]
    - [0.00, 0.06, -0.04, 0.02, -0.01]
    - [-0.10, 0.05, 0.03, -0.02, 0.01]
    - [0.00, -0.05, 0.04, 0.02, -0.01]
    - [0.10, 0.04, -0.03, 0.02, 0.01]
    - [0.00, 0.06, 0.04, -0.03, 0.02]
  offset: [0.0, 0.3, 0.0, -0.9, 0.0, 0.5, 0.0]
