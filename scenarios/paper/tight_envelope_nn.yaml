extends: fig2_unconstrained.yaml
name: tight_envelope_nn
description: >
  The unconstrained NN baseline of Fig. 2 (k1 re-tuned to the TVBLF law's accuracy) under the binding funnel
  envelope of tight_envelope_tvblf.yaml. The baseline does not use the envelope; the run shows whether it stays
  inside anyway.
envelope:
  kind: funnel
  below: {initial: 0.2, final: 0.001, rate: 2.0}
  above: {initial: 0.2, final: 0.001, rate: 2.0}
