extends: smc.yaml
name: smc_sign
description: >
  smc.yaml with a zero boundary layer: the switching term is K sign(s), which flips by 2K every control period once
  s reaches zero, the textbook chattering the article's claim is measured against (tvblf compare: tv_tau, hf_tau,
  zcr_dde1).
controller:
  boundary_layer: 0.0
