extends: ../../configs/article.yaml
name: tight_envelope_tvblf
description: >
  A claim the article implies but never shows: with an envelope tight enough to bind, the proposed law keeps theta
  inside it. The band around sin t shrinks from 0.2 rad to 1 mrad on each side (rate 2/s), five times narrower
  than the ~5 mrad error of the article's law in the affine envelope (Fig. 1). Compare with tight_envelope_nn.yaml,
  the unconstrained baseline under the same envelope.
duration: 20.0
envelope:
  kind: funnel
  below: {initial: 0.2, final: 0.001, rate: 2.0}
  above: {initial: 0.2, final: 0.001, rate: 2.0}
