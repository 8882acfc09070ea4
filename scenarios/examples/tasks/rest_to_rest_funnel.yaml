extends: pick_place.yaml
name: rest_to_rest_funnel
description: >
  The article's law (tvblf_nn) on the rest-to-rest pick-and-place, inside a funnel that shrinks from 0.2 rad to
  1 mrad on each side of the reference (rate 2/s, as configs/constrained/conditions/bind.yaml): a barrier whose
  reference stops and starts again, a case the article never shows (docs/tasks.md reports what happens at the
  start and at each stop).
envelope:
  kind: funnel
  below: {initial: 0.2, final: 0.001, rate: 2.0}
  above: {initial: 0.2, final: 0.001, rate: 2.0}
