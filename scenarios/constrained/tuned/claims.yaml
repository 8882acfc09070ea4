# The constrained study re-judged with tuned gains (issue 26; docs/rivals.md section 7). Each claim is judged on
# the hand-matched runs of scenarios/constrained/ (its id) and, under the condition `tuned`, on the same laws with
# the gains `tvblf tune` found for them (id.tuned): tvblf_nn, nn, ppc and funnel each tuned by
# scenarios/constrained/tuned/tune_<law>.yaml with one budget (100 trials), sampler (TPE, seed 0, 10 random
# startup trials, batches of 8), objective (the worst joint's RMS e1 after 2 s, worst of the bind, drag and noise
# conditions) and constraints (min_margin > 0 and at most 5 % of the time at a torque limit, every condition).
# C3 is also judged with both laws tuned for it (tune_c3_<law>.yaml: the least torque variation at Fig. 1's
# accuracy, in the article's wide envelope with sensor noise). The tuned gains are in methods/<law>.yaml (the best
# trials, full precision). `expected` and `under` record the measured findings (full and --quick runs).
# Judged by `tvblf reproduce --claims scenarios/constrained/tuned/claims.yaml`.

runs:
  bind_tvblf_nn: {scenario: ../runs/bind_tvblf_nn.yaml, quick_duration: 10.0}
  tuned_bind_tvblf_nn: {scenario: runs/tuned_bind_tvblf_nn.yaml, quick_duration: 10.0}
  bind_nn: {scenario: ../runs/bind_nn.yaml, quick_duration: 10.0}
  bind_ppc: {scenario: ../runs/bind_ppc.yaml, quick_duration: 10.0}
  tuned_bind_ppc: {scenario: runs/tuned_bind_ppc.yaml, quick_duration: 20.0}
  bind_funnel: {scenario: ../runs/bind_funnel.yaml, quick_duration: 10.0}
  tuned_bind_funnel: {scenario: runs/tuned_bind_funnel.yaml, quick_duration: 20.0}
  drag_tvblf_nn: {scenario: ../runs/drag_tvblf_nn.yaml, quick_duration: 10.0}
  tuned_drag_tvblf_nn: {scenario: runs/tuned_drag_tvblf_nn.yaml, quick_duration: 10.0}
  drag_nn: {scenario: ../runs/drag_nn.yaml, quick_duration: 10.0}
  drag_ppc: {scenario: ../runs/drag_ppc.yaml, quick_duration: 10.0}
  tuned_drag_ppc: {scenario: runs/tuned_drag_ppc.yaml, quick_duration: 10.0}
  drag_funnel: {scenario: ../runs/drag_funnel.yaml, quick_duration: 10.0}
  tuned_drag_funnel: {scenario: runs/tuned_drag_funnel.yaml, quick_duration: 10.0}
  noise_tvblf_nn: {scenario: ../runs/noise_tvblf_nn.yaml, quick_duration: 10.0}
  tuned_noise_tvblf_nn: {scenario: runs/tuned_noise_tvblf_nn.yaml, quick_duration: 10.0}
  noise_nn: {scenario: ../runs/noise_nn.yaml, quick_duration: 10.0}
  noise_ppc: {scenario: ../runs/noise_ppc.yaml, quick_duration: 10.0}
  tuned_noise_ppc: {scenario: runs/tuned_noise_ppc.yaml, quick_duration: 10.0}
  noise_funnel: {scenario: ../runs/noise_funnel.yaml, quick_duration: 10.0}
  tuned_noise_funnel: {scenario: runs/tuned_noise_funnel.yaml, quick_duration: 10.0}
  limits_tvblf_nn: {scenario: ../runs/limits_tvblf_nn.yaml, quick_duration: 10.0}
  tuned_limits_tvblf_nn: {scenario: runs/tuned_limits_tvblf_nn.yaml, quick_duration: 10.0}
  limits_nn: {scenario: ../runs/limits_nn.yaml, quick_duration: 10.0}
  limits_ppc: {scenario: ../runs/limits_ppc.yaml, quick_duration: 10.0}
  tuned_limits_ppc: {scenario: runs/tuned_limits_ppc.yaml, quick_duration: 20.0}
  limits_funnel: {scenario: ../runs/limits_funnel.yaml, quick_duration: 10.0}
  tuned_limits_funnel: {scenario: runs/tuned_limits_funnel.yaml, quick_duration: 10.0}
  wide_noise_tvblf_nn: {scenario: runs/wide_noise_tvblf_nn.yaml, quick_duration: 10.0}
  c3_wide_noise_tvblf_nn: {scenario: runs/c3_wide_noise_tvblf_nn.yaml, quick_duration: 10.0}
  wide_noise_nn: {scenario: runs/wide_noise_nn.yaml, quick_duration: 10.0}
  c3_wide_noise_nn: {scenario: runs/c3_wide_noise_nn.yaml, quick_duration: 10.0}

conditions:
  tuned:
    description: every law with the gains tvblf tune found for it (scenarios/constrained/tuned/tune_<law>.yaml)
    runs:
      bind_tvblf_nn: tuned_bind_tvblf_nn
      bind_ppc: tuned_bind_ppc
      bind_funnel: tuned_bind_funnel
      drag_tvblf_nn: tuned_drag_tvblf_nn
      drag_ppc: tuned_drag_ppc
      drag_funnel: tuned_drag_funnel
      noise_tvblf_nn: tuned_noise_tvblf_nn
      noise_ppc: tuned_noise_ppc
      noise_funnel: tuned_noise_funnel
      limits_tvblf_nn: tuned_limits_tvblf_nn
      limits_ppc: tuned_limits_ppc
      limits_funnel: tuned_limits_funnel
  tuned_for_c3:
    description: tvblf_nn and nn each tuned for the least torque variation at Fig. 1's accuracy (tune_c3_<law>.yaml)
    runs: {wide_noise_tvblf_nn: c3_wide_noise_tvblf_nn, wide_noise_nn: c3_wide_noise_nn}

figures:
  bind: {runs: [tuned_bind_tvblf_nn, bind_nn, tuned_bind_ppc, tuned_bind_funnel], title: "Tuned gains: the binding funnel", figures: [band, torque]}
  drag: {runs: [tuned_drag_tvblf_nn, drag_nn, tuned_drag_ppc, tuned_drag_funnel], title: "Tuned gains: the binding funnel during the 10 kg drag", figures: [band, torque]}
  noise: {runs: [tuned_noise_tvblf_nn, noise_nn, tuned_noise_ppc, tuned_noise_funnel], title: "Tuned gains: the binding funnel with sensor noise", figures: [band, torque]}
  c3: {runs: [wide_noise_tvblf_nn, wide_noise_nn, c3_wide_noise_tvblf_nn, c3_wide_noise_nn], title: "C3, wide envelope with noise: hand-matched and tuned for it", figures: [torque, acceleration]}

summary:
  window: {start: 2.0}
  metrics: [max_e1, rms_e1, min_margin, violation_time, max_band_use, tv_tau, hf_ddq, peak_tau, sat_fraction]

claims:
  - id: bind_tvblf_nn_keeps
    statement: >
      In the binding funnel, the article's TVBLF law (tvblf_nn) keeps every joint strictly inside the band for the whole run.
    criteria:
      - {kind: threshold, run: bind_tvblf_nn, metric: min_margin, window: {start: 0.0}, op: ">", value: 0.0}
    expected: reproduced
    under: {tuned: reproduced}
    note: >
      A positive margin on every joint at every logged step.

  - id: bind_nn_keeps
    statement: >
      In the binding funnel, the unconstrained NN baseline (nn) keeps every joint strictly inside the band for the whole run.
    criteria:
      - {kind: threshold, run: bind_nn, metric: min_margin, window: {start: 0.0}, op: ">", value: 0.0}
    expected: not_reproduced
    note: >
      A positive margin on every joint at every logged step. No trial of nn's tune kept the funnel: it has no tuned gains, so no tuned variant.

  - id: bind_ppc_keeps
    statement: >
      In the binding funnel, prescribed performance control (ppc) keeps every joint strictly inside the band for the whole run.
    criteria:
      - {kind: threshold, run: bind_ppc, metric: min_margin, window: {start: 0.0}, op: ">", value: 0.0}
    expected: reproduced
    under: {tuned: reproduced}
    note: >
      A positive margin on every joint at every logged step.

  - id: bind_funnel_keeps
    statement: >
      In the binding funnel, funnel control (funnel) keeps every joint strictly inside the band for the whole run.
    criteria:
      - {kind: threshold, run: bind_funnel, metric: min_margin, window: {start: 0.0}, op: ">", value: 0.0}
    expected: reproduced
    under: {tuned: reproduced}
    note: >
      A positive margin on every joint at every logged step.

  - id: drag_tvblf_nn_keeps
    statement: >
      In the binding funnel during the 10 kg drag, the article's TVBLF law (tvblf_nn) keeps every joint strictly inside the band for the whole run.
    criteria:
      - {kind: threshold, run: drag_tvblf_nn, metric: min_margin, window: {start: 0.0}, op: ">", value: 0.0}
    expected: reproduced
    under: {tuned: reproduced}
    note: >
      A positive margin on every joint at every logged step.

  - id: drag_nn_keeps
    statement: >
      In the binding funnel during the 10 kg drag, the unconstrained NN baseline (nn) keeps every joint strictly inside the band for the whole run.
    criteria:
      - {kind: threshold, run: drag_nn, metric: min_margin, window: {start: 0.0}, op: ">", value: 0.0}
    expected: not_reproduced
    note: >
      A positive margin on every joint at every logged step. No trial of nn's tune kept the funnel: it has no tuned gains, so no tuned variant.

  - id: drag_ppc_keeps
    statement: >
      In the binding funnel during the 10 kg drag, prescribed performance control (ppc) keeps every joint strictly inside the band for the whole run.
    criteria:
      - {kind: threshold, run: drag_ppc, metric: min_margin, window: {start: 0.0}, op: ">", value: 0.0}
    expected: reproduced
    under: {tuned: reproduced}
    note: >
      A positive margin on every joint at every logged step.

  - id: drag_funnel_keeps
    statement: >
      In the binding funnel during the 10 kg drag, funnel control (funnel) keeps every joint strictly inside the band for the whole run.
    criteria:
      - {kind: threshold, run: drag_funnel, metric: min_margin, window: {start: 0.0}, op: ">", value: 0.0}
    expected: reproduced
    under: {tuned: reproduced}
    note: >
      A positive margin on every joint at every logged step.

  - id: noise_tvblf_nn_keeps
    statement: >
      In the binding funnel with sensor noise, the article's TVBLF law (tvblf_nn) keeps every joint strictly inside the band for the whole run.
    criteria:
      - {kind: threshold, run: noise_tvblf_nn, metric: min_margin, window: {start: 0.0}, op: ">", value: 0.0}
    expected: reproduced
    under: {tuned: reproduced}
    note: >
      A positive margin on every joint at every logged step.

  - id: noise_nn_keeps
    statement: >
      In the binding funnel with sensor noise, the unconstrained NN baseline (nn) keeps every joint strictly inside the band for the whole run.
    criteria:
      - {kind: threshold, run: noise_nn, metric: min_margin, window: {start: 0.0}, op: ">", value: 0.0}
    expected: not_reproduced
    note: >
      A positive margin on every joint at every logged step. No trial of nn's tune kept the funnel: it has no tuned gains, so no tuned variant.

  - id: noise_ppc_keeps
    statement: >
      In the binding funnel with sensor noise, prescribed performance control (ppc) keeps every joint strictly inside the band for the whole run.
    criteria:
      - {kind: threshold, run: noise_ppc, metric: min_margin, window: {start: 0.0}, op: ">", value: 0.0}
    expected: reproduced
    under: {tuned: reproduced}
    note: >
      A positive margin on every joint at every logged step.

  - id: noise_funnel_keeps
    statement: >
      In the binding funnel with sensor noise, funnel control (funnel) keeps every joint strictly inside the band for the whole run.
    criteria:
      - {kind: threshold, run: noise_funnel, metric: min_margin, window: {start: 0.0}, op: ">", value: 0.0}
    expected: reproduced
    under: {tuned: reproduced}
    note: >
      A positive margin on every joint at every logged step.

  - id: limits_tvblf_nn_keeps
    statement: >
      In the binding funnel with sensor noise and torque limits near the demand, the article's TVBLF law (tvblf_nn) keeps every joint strictly inside the band for the whole run.
    criteria:
      - {kind: threshold, run: limits_tvblf_nn, metric: min_margin, window: {start: 0.0}, op: ">", value: 0.0}
    expected: reproduced
    under: {tuned: reproduced}
    note: >
      A positive margin on every joint at every logged step. The limits condition was not among the tuning's conditions.

  - id: limits_nn_keeps
    statement: >
      In the binding funnel with sensor noise and torque limits near the demand, the unconstrained NN baseline (nn) keeps every joint strictly inside the band for the whole run.
    criteria:
      - {kind: threshold, run: limits_nn, metric: min_margin, window: {start: 0.0}, op: ">", value: 0.0}
    expected: not_reproduced
    note: >
      A positive margin on every joint at every logged step. The limits condition was not among the tuning's conditions. No trial of nn's tune kept the funnel: it has no tuned gains, so no tuned variant.

  - id: limits_ppc_keeps
    statement: >
      In the binding funnel with sensor noise and torque limits near the demand, prescribed performance control (ppc) keeps every joint strictly inside the band for the whole run.
    criteria:
      - {kind: threshold, run: limits_ppc, metric: min_margin, window: {start: 0.0}, op: ">", value: 0.0}
    expected: reproduced
    under: {tuned: not_reproduced}
    note: >
      A positive margin on every joint at every logged step. The limits condition was not among the tuning's conditions.

  - id: limits_funnel_keeps
    statement: >
      In the binding funnel with sensor noise and torque limits near the demand, funnel control (funnel) keeps every joint strictly inside the band for the whole run.
    criteria:
      - {kind: threshold, run: limits_funnel, metric: min_margin, window: {start: 0.0}, op: ">", value: 0.0}
    expected: reproduced
    under: {tuned: reproduced}
    note: >
      A positive margin on every joint at every logged step. The limits condition was not among the tuning's conditions.

  - id: noise_tvblf_nn_chatters_no_more
    statement: >
      With sensor noise in the binding funnel, the article's TVBLF law (tvblf_nn) chatters no more than the unconstrained baseline (torque total variation, every joint).
    criteria:
      - {kind: ordering, lower: noise_tvblf_nn, higher: noise_nn, metric: tv_tau, window: {start: 1.0}, factor: 1.0}
    expected: not_reproduced
    under: {tuned: not_reproduced}
    note: >
      As scenarios/constrained/claims.yaml; under tuned the constrained law has its tuned gains; nn keeps Fig. 2's (no trial of its tune kept the funnel).

  - id: noise_ppc_chatters_no_more
    statement: >
      With sensor noise in the binding funnel, prescribed performance control (ppc) chatters no more than the unconstrained baseline (torque total variation, every joint).
    criteria:
      - {kind: ordering, lower: noise_ppc, higher: noise_nn, metric: tv_tau, window: {start: 1.0}, factor: 1.0}
    expected: not_reproduced
    under: {tuned: not_reproduced}
    note: >
      As scenarios/constrained/claims.yaml; under tuned the constrained law has its tuned gains; nn keeps Fig. 2's (no trial of its tune kept the funnel).

  - id: noise_funnel_chatters_no_more
    statement: >
      With sensor noise in the binding funnel, funnel control (funnel) chatters no more than the unconstrained baseline (torque total variation, every joint).
    criteria:
      - {kind: ordering, lower: noise_funnel, higher: noise_nn, metric: tv_tau, window: {start: 1.0}, factor: 1.0}
    expected: not_reproduced
    under: {tuned: not_reproduced}
    note: >
      As scenarios/constrained/claims.yaml; under tuned the constrained law has its tuned gains; nn keeps Fig. 2's (no trial of its tune kept the funnel).

  - id: bind_ppc_more_accurate_than_tvblf_nn
    statement: >
      In the binding funnel, prescribed performance control (ppc) tracks more accurately than the article's TVBLF law (tvblf_nn) (the worst joint's RMS e1 after 2 s).
    criteria:
      - {kind: ordering, lower: bind_ppc, higher: bind_tvblf_nn, metric: rms_e1, window: {start: 2.0}, require: max, factor: 1.0}
    expected: reproduced
    under: {tuned: reproduced}
    note: >
      The ranking of the hand-matched study (docs/rivals.md, comparison table); does it survive fair tuning?

  - id: bind_tvblf_nn_more_accurate_than_funnel
    statement: >
      In the binding funnel, the article's TVBLF law (tvblf_nn) tracks more accurately than funnel control (funnel) (the worst joint's RMS e1 after 2 s).
    criteria:
      - {kind: ordering, lower: bind_tvblf_nn, higher: bind_funnel, metric: rms_e1, window: {start: 2.0}, require: max, factor: 1.0}
    expected: reproduced
    under: {tuned: not_reproduced}
    note: >
      The ranking of the hand-matched study (docs/rivals.md, comparison table); does it survive fair tuning?

  - id: bind_ppc_more_accurate_than_funnel
    statement: >
      In the binding funnel, prescribed performance control (ppc) tracks more accurately than funnel control (funnel) (the worst joint's RMS e1 after 2 s).
    criteria:
      - {kind: ordering, lower: bind_ppc, higher: bind_funnel, metric: rms_e1, window: {start: 2.0}, require: max, factor: 1.0}
    expected: reproduced
    under: {tuned: reproduced}
    note: >
      The ranking of the hand-matched study (docs/rivals.md, comparison table); does it survive fair tuning?

  - id: drag_ppc_more_accurate_than_tvblf_nn
    statement: >
      In the binding funnel during the 10 kg drag, prescribed performance control (ppc) tracks more accurately than the article's TVBLF law (tvblf_nn) (the worst joint's RMS e1 after 2 s).
    criteria:
      - {kind: ordering, lower: drag_ppc, higher: drag_tvblf_nn, metric: rms_e1, window: {start: 2.0}, require: max, factor: 1.0}
    expected: not_reproduced
    under: {tuned: not_reproduced}
    note: >
      The ranking of the hand-matched study (docs/rivals.md, comparison table); does it survive fair tuning?

  - id: drag_tvblf_nn_more_accurate_than_funnel
    statement: >
      In the binding funnel during the 10 kg drag, the article's TVBLF law (tvblf_nn) tracks more accurately than funnel control (funnel) (the worst joint's RMS e1 after 2 s).
    criteria:
      - {kind: ordering, lower: drag_tvblf_nn, higher: drag_funnel, metric: rms_e1, window: {start: 2.0}, require: max, factor: 1.0}
    expected: reproduced
    under: {tuned: reproduced}
    note: >
      The ranking of the hand-matched study (docs/rivals.md, comparison table); does it survive fair tuning?

  - id: drag_ppc_more_accurate_than_funnel
    statement: >
      In the binding funnel during the 10 kg drag, prescribed performance control (ppc) tracks more accurately than funnel control (funnel) (the worst joint's RMS e1 after 2 s).
    criteria:
      - {kind: ordering, lower: drag_ppc, higher: drag_funnel, metric: rms_e1, window: {start: 2.0}, require: max, factor: 1.0}
    expected: reproduced
    under: {tuned: not_reproduced}
    note: >
      The ranking of the hand-matched study (docs/rivals.md, comparison table); does it survive fair tuning?

  - id: noise_ppc_more_accurate_than_tvblf_nn
    statement: >
      In the binding funnel with sensor noise, prescribed performance control (ppc) tracks more accurately than the article's TVBLF law (tvblf_nn) (the worst joint's RMS e1 after 2 s).
    criteria:
      - {kind: ordering, lower: noise_ppc, higher: noise_tvblf_nn, metric: rms_e1, window: {start: 2.0}, require: max, factor: 1.0}
    expected: reproduced
    under: {tuned: reproduced}
    note: >
      The ranking of the hand-matched study (docs/rivals.md, comparison table); does it survive fair tuning?

  - id: noise_tvblf_nn_more_accurate_than_funnel
    statement: >
      In the binding funnel with sensor noise, the article's TVBLF law (tvblf_nn) tracks more accurately than funnel control (funnel) (the worst joint's RMS e1 after 2 s).
    criteria:
      - {kind: ordering, lower: noise_tvblf_nn, higher: noise_funnel, metric: rms_e1, window: {start: 2.0}, require: max, factor: 1.0}
    expected: reproduced
    under: {tuned: not_reproduced}
    note: >
      The ranking of the hand-matched study (docs/rivals.md, comparison table); does it survive fair tuning?

  - id: noise_ppc_more_accurate_than_funnel
    statement: >
      In the binding funnel with sensor noise, prescribed performance control (ppc) tracks more accurately than funnel control (funnel) (the worst joint's RMS e1 after 2 s).
    criteria:
      - {kind: ordering, lower: noise_ppc, higher: noise_funnel, metric: rms_e1, window: {start: 2.0}, require: max, factor: 1.0}
    expected: reproduced
    under: {tuned: not_reproduced}
    note: >
      The ranking of the hand-matched study (docs/rivals.md, comparison table); does it survive fair tuning?

  - id: noise_tvblf_nn_rarely_saturates
    statement: >
      With sensor noise in the binding funnel, the article's TVBLF law (tvblf_nn) spends at most 5 % of the time (after 2 s) at a torque limit on every joint.
    criteria:
      - {kind: threshold, run: noise_tvblf_nn, metric: sat_fraction, window: {start: 2.0}, op: "<=", value: 0.05}
    expected: not_reproduced
    under: {tuned: reproduced}
    note: >
      The tuning's second constraint, judged on the hand-matched gains too.

  - id: noise_nn_rarely_saturates
    statement: >
      With sensor noise in the binding funnel, the unconstrained NN baseline (nn) spends at most 5 % of the time (after 2 s) at a torque limit on every joint.
    criteria:
      - {kind: threshold, run: noise_nn, metric: sat_fraction, window: {start: 2.0}, op: "<=", value: 0.05}
    expected: reproduced
    note: >
      The tuning's second constraint, judged on the hand-matched gains too.

  - id: noise_ppc_rarely_saturates
    statement: >
      With sensor noise in the binding funnel, prescribed performance control (ppc) spends at most 5 % of the time (after 2 s) at a torque limit on every joint.
    criteria:
      - {kind: threshold, run: noise_ppc, metric: sat_fraction, window: {start: 2.0}, op: "<=", value: 0.05}
    expected: not_reproduced
    under: {tuned: reproduced}
    note: >
      The tuning's second constraint, judged on the hand-matched gains too.

  - id: noise_funnel_rarely_saturates
    statement: >
      With sensor noise in the binding funnel, funnel control (funnel) spends at most 5 % of the time (after 2 s) at a torque limit on every joint.
    criteria:
      - {kind: threshold, run: noise_funnel, metric: sat_fraction, window: {start: 2.0}, op: "<=", value: 0.05}
    expected: reproduced
    under: {tuned: reproduced}
    note: >
      The tuning's second constraint, judged on the hand-matched gains too.

  - id: tuned_tvblf_nn_more_accurate_than_hand
    statement: >
      Tuned, the article's TVBLF law (tvblf_nn) tracks more accurately than with its hand-matched gains under the drag (the worst joint's RMS e1 after 2 s).
    criteria:
      - {kind: ordering, lower: tuned_drag_tvblf_nn, higher: drag_tvblf_nn, metric: rms_e1, window: {start: 2.0}, require: max, factor: 1.0}
    expected: not_reproduced
    note: >
      The drag is the condition that set every law's objective (the worst of bind, drag and noise) except where noted in docs/rivals.md.

  - id: tuned_ppc_more_accurate_than_hand
    statement: >
      Tuned, prescribed performance control (ppc) tracks more accurately than with its hand-matched gains under the drag (the worst joint's RMS e1 after 2 s).
    criteria:
      - {kind: ordering, lower: tuned_drag_ppc, higher: drag_ppc, metric: rms_e1, window: {start: 2.0}, require: max, factor: 1.0}
    expected: not_reproduced
    note: >
      The drag is the condition that set every law's objective (the worst of bind, drag and noise) except where noted in docs/rivals.md.

  - id: tuned_funnel_more_accurate_than_hand
    statement: >
      Tuned, funnel control (funnel) tracks more accurately than with its hand-matched gains under the drag (the worst joint's RMS e1 after 2 s).
    criteria:
      - {kind: ordering, lower: tuned_drag_funnel, higher: drag_funnel, metric: rms_e1, window: {start: 2.0}, require: max, factor: 1.0}
    expected: reproduced
    note: >
      The drag is the condition that set every law's objective (the worst of bind, drag and noise) except where noted in docs/rivals.md.

  - id: C3_wide_noise
    statement: >
      The article's claim C3 in its own wide envelope with sensor noise: the TVBLF law chatters less than the unconstrained NN law at similar accuracy (Fig. 1's: RMS e1 below 5 mrad on every joint after 1 s; at least 10 % less torque total variation and high-frequency acceleration on every joint).
    criteria:
      - {kind: threshold, run: wide_noise_tvblf_nn, metric: rms_e1, window: {start: 1.0}, op: "<", value: 0.005}
      - {kind: threshold, run: wide_noise_nn, metric: rms_e1, window: {start: 1.0}, op: "<", value: 0.005}
      - {kind: ordering, lower: wide_noise_tvblf_nn, higher: wide_noise_nn, metric: tv_tau, window: {start: 1.0}, factor: 0.9}
      - {kind: ordering, lower: wide_noise_tvblf_nn, higher: wide_noise_nn, metric: hf_ddq, window: {start: 1.0}, factor: 0.9}
    expected: not_reproduced
    under: {tuned_for_c3: reproduced}
    note: >
      Hand-matched: the article's gains and Fig. 2's. Under tuned_for_c3 both laws are tuned for it (the least torque variation subject to the accuracy bound and the envelope).

