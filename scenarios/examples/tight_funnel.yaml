extends: ../../configs/article.yaml
name: tight_funnel
description: >
  A funnel envelope that binds: the allowed band around sin t shrinks from 0.2 rad to 5 mrad on both sides with a
  time constant of 0.5 s. The barrier term of the TVBLF law keeps every joint inside it.
duration: 10.0
envelope:
  kind: funnel
  below: {initial: 0.2, final: 0.005, rate: 2.0}
  above: {initial: 0.2, final: 0.005, rate: 2.0}
