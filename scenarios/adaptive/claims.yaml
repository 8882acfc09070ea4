# The adaptive-control canon beside the article's network (issue 27): the article's law (printed and designed
# network), nn, slotine_li, tdc, cbf, ppc and computed torque under the nominal task, a payload picked up mid-run, a
# 20 % model error, the Fig. 5 drag, sensor noise and the binding funnel, on the iiwa14 and planar2. Judged by
# `tvblf reproduce --claims scenarios/adaptive/claims.yaml` (format: tvblf_cli/analysis/claims.py).
#
# The criteria were written from the statements before the study's runs (after the laws' defaults were chosen, on
# other runs: docs/canon.md); `expected` is the measured finding, so a changed finding fails the reproduction and is
# a reviewed edit of this file. not_reproduced is a finding like any other.

runs:
  bind_printed:
    scenario: runs/bind_printed.yaml
    quick_duration: 6.0
  bind_designed:
    scenario: runs/bind_designed.yaml
    quick_duration: 6.0
  bind_nn:
    scenario: runs/bind_nn.yaml
    quick_duration: 6.0
  bind_slotine_li:
    scenario: runs/bind_slotine_li.yaml
    quick_duration: 6.0
  bind_tdc:
    scenario: runs/bind_tdc.yaml
    quick_duration: 6.0
  bind_cbf:
    scenario: runs/bind_cbf.yaml
    quick_duration: 6.0
  bind_ppc:
    scenario: runs/bind_ppc.yaml
    quick_duration: 6.0
  bind_cbf_error:
    scenario: runs/bind_cbf.yaml
    quick_duration: 6.0
    overrides:
    - controller.model_error.mass_scale=0.8
  nominal_designed:
    scenario: runs/nominal_designed.yaml
    quick_duration: 20.0  # full length in --quick too: the designed network learns over ~10 s
  nominal_tdc:
    scenario: runs/nominal_tdc.yaml
    quick_duration: 20.0  # full length in --quick too: the designed network learns over ~10 s
  nominal_slotine_li:
    scenario: runs/nominal_slotine_li.yaml
    quick_duration: 20.0  # full length in --quick too: the designed network learns over ~10 s
  nominal_cbf:
    scenario: runs/nominal_cbf.yaml
    quick_duration: 20.0  # full length in --quick too: the designed network learns over ~10 s
  payload_designed:
    scenario: runs/payload_designed.yaml
    quick_duration: 8.0
  payload_slotine_li:
    scenario: runs/payload_slotine_li.yaml
    quick_duration: 8.0
  payload_tdc:
    scenario: runs/payload_tdc.yaml
    quick_duration: 8.0
  payload_computed_torque:
    scenario: runs/payload_computed_torque.yaml
    quick_duration: 8.0
  error_slotine_li:
    scenario: runs/error_slotine_li.yaml
    quick_duration: 8.0
    overrides:
    - controller.model_error.mass_scale=0.8
  error_tdc:
    scenario: runs/error_tdc.yaml
    quick_duration: 8.0
    overrides:
    - controller.model_error.mass_scale=0.8
  error_cbf:
    scenario: runs/error_cbf.yaml
    quick_duration: 8.0
    overrides:
    - controller.model_error.mass_scale=0.8
  error_computed_torque:
    scenario: runs/error_computed_torque.yaml
    quick_duration: 8.0
    overrides:
    - controller.model_error.mass_scale=0.8
  drag_designed:
    scenario: runs/drag_designed.yaml
    quick_duration: 10.0
  drag_slotine_li:
    scenario: runs/drag_slotine_li.yaml
    quick_duration: 10.0
  drag_tdc:
    scenario: runs/drag_tdc.yaml
    quick_duration: 10.0
  drag_cbf:
    scenario: runs/drag_cbf.yaml
    quick_duration: 10.0
  noise_designed:
    scenario: runs/noise_designed.yaml
    quick_duration: 6.0
  noise_slotine_li:
    scenario: runs/noise_slotine_li.yaml
    quick_duration: 6.0
  noise_tdc:
    scenario: runs/noise_tdc.yaml
    quick_duration: 6.0
  noise_cbf:
    scenario: runs/noise_cbf.yaml
    quick_duration: 6.0
  noise_ppc:
    scenario: runs/noise_ppc.yaml
    quick_duration: 6.0
  planar2_slotine_li_payload:
    scenario: runs/planar2_slotine_li_payload.yaml
    quick_duration: 8.0
  planar2_computed_torque_payload:
    scenario: runs/planar2_computed_torque_payload.yaml
    quick_duration: 8.0
  planar2_tdc_payload:
    scenario: runs/planar2_tdc_payload.yaml
    quick_duration: 8.0
  pick_payload_slotine_li:
    scenario: runs/pick_payload_slotine_li.yaml
    quick_duration: 10.0  # full length in --quick too: the claims judge the final hold at home (9-10 s)
  pick_payload_tdc:
    scenario: runs/pick_payload_tdc.yaml
    quick_duration: 10.0  # full length in --quick too: the claims judge the final hold at home (9-10 s)
  pick_payload_computed_torque:
    scenario: runs/pick_payload_computed_torque.yaml
    quick_duration: 10.0  # full length in --quick too: the claims judge the final hold at home (9-10 s)
  pick_payload_printed:
    scenario: runs/pick_payload_printed.yaml
    quick_duration: 10.0  # full length in --quick too: the claims judge the final hold at home (9-10 s)
figures:
  bind:
    runs:
    - bind_printed
    - bind_designed
    - bind_nn
    - bind_slotine_li
    - bind_tdc
    - bind_cbf
    - bind_ppc
    title: The binding funnel (0.2 rad -> 1 mrad)
    figures:
    - band
    - torque
  payload:
    runs:
    - payload_designed
    - payload_slotine_li
    - payload_tdc
    - payload_computed_torque
    title: A 5 kg payload at t = 3 s
    figures:
    - position_error
summary:
  window:
    start: 2.0
  metrics:
  - max_e1
  - rms_e1
  - min_margin
  - violations
  - tv_tau
  - hf_tau
  - peak_tau
  - fit_ratio
  - param_err
  - rms_y_err
claims:
- id: bind_printed_keeps
  statement: Under the binding funnel (0.2 rad -> 1 mrad), the article's law with its printed network (tvblf_nn) keeps every
    joint strictly inside the band for the whole run.
  criteria:
  - kind: threshold
    run: bind_printed
    metric: min_margin
    window:
      start: 0.0
    op: '>'
    value: 0.0
  expected: reproduced
  note: 'Kept: a positive margin on every joint at every logged step.'
- id: bind_designed_keeps
  statement: Under the binding funnel (0.2 rad -> 1 mrad), the article's law with the designed network keeps every joint strictly
    inside the band for the whole run.
  criteria:
  - kind: threshold
    run: bind_designed
    metric: min_margin
    window:
      start: 0.0
    op: '>'
    value: 0.0
  expected: reproduced
  note: 'Kept: a positive margin on every joint at every logged step.'
- id: bind_nn_keeps
  statement: Under the binding funnel (0.2 rad -> 1 mrad), the unconstrained NN baseline with the designed network (nn) keeps
    every joint strictly inside the band for the whole run.
  criteria:
  - kind: threshold
    run: bind_nn
    metric: min_margin
    window:
      start: 0.0
    op: '>'
    value: 0.0
  expected: reproduced
  note: 'Kept: a positive margin on every joint at every logged step.'
- id: bind_slotine_li_keeps
  statement: Under the binding funnel (0.2 rad -> 1 mrad), Slotine-Li adaptive control (slotine_li) keeps every joint strictly
    inside the band for the whole run.
  criteria:
  - kind: threshold
    run: bind_slotine_li
    metric: min_margin
    window:
      start: 0.0
    op: '>'
    value: 0.0
  expected: reproduced
  note: 'Kept: a positive margin on every joint at every logged step.'
- id: bind_tdc_keeps
  statement: Under the binding funnel (0.2 rad -> 1 mrad), time-delay control (tdc) keeps every joint strictly inside the
    band for the whole run.
  criteria:
  - kind: threshold
    run: bind_tdc
    metric: min_margin
    window:
      start: 0.0
    op: '>'
    value: 0.0
  expected: reproduced
  note: 'Kept: a positive margin on every joint at every logged step.'
- id: bind_cbf_keeps
  statement: Under the binding funnel (0.2 rad -> 1 mrad), the CBF safety filter over computed torque (cbf) keeps every joint
    strictly inside the band for the whole run.
  criteria:
  - kind: threshold
    run: bind_cbf
    metric: min_margin
    window:
      start: 0.0
    op: '>'
    value: 0.0
  expected: reproduced
  note: 'Kept: a positive margin on every joint at every logged step.'
- id: bind_ppc_keeps
  statement: Under the binding funnel (0.2 rad -> 1 mrad), prescribed performance control (ppc) keeps every joint strictly
    inside the band for the whole run.
  criteria:
  - kind: threshold
    run: bind_ppc
    metric: min_margin
    window:
      start: 0.0
    op: '>'
    value: 0.0
  expected: reproduced
  note: 'Kept: a positive margin on every joint at every logged step.'
- id: bind_cbf_error_keeps
  statement: Under the binding funnel, the CBF filter keeps every joint inside the band when its model is 20 % too light (mass_scale
    0.8).
  criteria:
  - kind: threshold
    run: bind_cbf_error
    metric: min_margin
    window:
      start: 0.0
    op: '>'
    value: 0.0
  expected: not_reproduced
  note: 'The filter predicts the acceleration through its model: a wrong model can let the barrier be crossed.'
- id: payload_slotine_li_beats_computed_torque
  statement: After a 5 kg payload is picked up (t = 3 s), Slotine-Li's tracking error is smaller than that of computed torque
    on the same model, on every joint.
  criteria:
  - kind: ordering
    lower: payload_slotine_li
    higher: payload_computed_torque
    metric: rms_e1
    window: &id001
      start: 4.0
  expected: not_reproduced
  note: RMS |e1| from t = 4 s (one second after the pickup) to the end.
- id: payload_slotine_li_beats_designed
  statement: After the payload, Slotine-Li's tracking error is smaller than that of the article's law with the designed network,
    on every joint.
  criteria:
  - kind: ordering
    lower: payload_slotine_li
    higher: payload_designed
    metric: rms_e1
    window: *id001
  expected: not_reproduced
  note: RMS |e1| from t = 4 s.
- id: payload_tdc_beats_designed
  statement: After the payload, time-delay control's tracking error is smaller than that of the article's law with the designed
    network, on every joint.
  criteria:
  - kind: ordering
    lower: payload_tdc
    higher: payload_designed
    metric: rms_e1
    window: *id001
  expected: reproduced
  note: RMS |e1| from t = 4 s.
- id: slotine_li_identifiable_part_converges
  statement: With a 20 % mass error, the torque Slotine-Li's estimate gets wrong along the trajectory, Y (a_hat - theta),
    falls at least tenfold from the first second to the last quarter of the run, on every joint.
  criteria:
  - kind: ordering
    lower: error_slotine_li
    higher: error_slotine_li
    metric: rms_y_err
    window:
      start_fraction: 0.75
    higher_window:
      start: 0.0
      end: 1.0
    factor: 0.1
  expected: not_reproduced
  note: 'rms_y_err: the RMS of controller/y_err. This is the identifiable part of the estimate: the combinations of parameters
    the trajectory excites.'
- id: slotine_li_parameters_converge
  statement: With a 20 % mass error, Slotine-Li's estimate of every link's 10 inertial parameters ends within 5 % of the arm
    file's values.
  criteria:
  - kind: threshold
    run: error_slotine_li
    metric: param_err
    window:
      start_fraction: 0.5
    op: <
    value: 0.05
  expected: not_reproduced
  note: 'param_err: |a_hat_i - theta_i| / |theta_i| over link i''s parameters, at the end of the run. Only identifiable combinations
    can converge (docs/canon.md).'
- id: error_slotine_li_beats_computed_torque
  statement: With a 20 % mass error, Slotine-Li tracks better than computed torque on the same wrong model, on every joint.
  criteria:
  - kind: ordering
    lower: error_slotine_li
    higher: error_computed_torque
    metric: rms_e1
    window:
      start_fraction: 0.5
  expected: not_reproduced
  note: RMS |e1| over the second half.
- id: error_tdc_beats_computed_torque
  statement: With a 20 % mass error, time-delay control (whose W_bar is read from the wrong model) tracks better than computed
    torque on that model, on every joint.
  criteria:
  - kind: ordering
    lower: error_tdc
    higher: error_computed_torque
    metric: rms_e1
    window:
      start_fraction: 0.5
  expected: not_reproduced
  note: RMS |e1| over the second half.
- id: tdc_matches_designed
  statement: 'On the article''s task, time-delay control matches the designed network''s tracking error (the learning study''s
    prediction that a learning network becomes a time-delay estimator): within a factor 2 either way on every joint.'
  criteria:
  - kind: ordering
    lower: nominal_tdc
    higher: nominal_designed
    metric: rms_e1
    window:
      start_fraction: 0.5
    factor: 2.0
  - kind: ordering
    lower: nominal_designed
    higher: nominal_tdc
    metric: rms_e1
    window:
      start_fraction: 0.5
    factor: 2.0
  expected: reproduced
  note: RMS |e1| over the second half; both laws with the article's error dynamics (k1 = 4, K2 = 30).
- id: tdc_estimate_fits_n
  statement: On the article's task, time-delay control's estimate fits N = tau - W_bar ddq better than the designed network's
    does (fit_ratio smaller on every joint).
  criteria:
  - kind: ordering
    lower: nominal_tdc
    higher: nominal_designed
    metric: fit_ratio
    window:
      start_fraction: 0.5
  expected: reproduced
  note: fit_ratio = RMS(n_hat - n_true) / RMS(n_true) over the second half; each law's own W_bar defines its n_true.
- id: drag_slotine_li_beats_designed
  statement: During the 10 kg drag, Slotine-Li adaptive control (slotine_li) tracks better than the article's law with the
    designed network, on every joint.
  criteria:
  - kind: ordering
    lower: drag_slotine_li
    higher: drag_designed
    metric: rms_e1
    window: &id002
      start: 5.5
      end: 10.0
  expected: not_reproduced
  note: RMS |e1| over [5.5, 10] s, inside the drag's window [4.5, 14] s.
- id: drag_tdc_beats_designed
  statement: During the 10 kg drag, time-delay control (tdc) tracks better than the article's law with the designed network,
    on every joint.
  criteria:
  - kind: ordering
    lower: drag_tdc
    higher: drag_designed
    metric: rms_e1
    window: *id002
  expected: not_reproduced
  note: RMS |e1| over [5.5, 10] s, inside the drag's window [4.5, 14] s.
- id: drag_cbf_beats_designed
  statement: During the 10 kg drag, the CBF safety filter over computed torque (cbf) tracks better than the article's law
    with the designed network, on every joint.
  criteria:
  - kind: ordering
    lower: drag_cbf
    higher: drag_designed
    metric: rms_e1
    window: *id002
  expected: not_reproduced
  note: RMS |e1| over [5.5, 10] s, inside the drag's window [4.5, 14] s.
- id: noise_slotine_li_chatters_less
  statement: 'Under sensor noise on the binding funnel, Slotine-Li adaptive control (slotine_li) chatters no more than the
    article''s law with the designed network: less high-frequency torque on every joint.'
  criteria:
  - kind: ordering
    lower: noise_slotine_li
    higher: noise_designed
    metric: hf_tau
    window:
      start_fraction: 0.5
  expected: reproduced
  note: 'hf_tau: mean-square torque above 10 Hz over the second half.'
- id: noise_tdc_chatters_less
  statement: 'Under sensor noise on the binding funnel, time-delay control (tdc) chatters no more than the article''s law
    with the designed network: less high-frequency torque on every joint.'
  criteria:
  - kind: ordering
    lower: noise_tdc
    higher: noise_designed
    metric: hf_tau
    window:
      start_fraction: 0.5
  expected: reproduced
  note: 'hf_tau: mean-square torque above 10 Hz over the second half.'
- id: noise_cbf_chatters_less
  statement: 'Under sensor noise on the binding funnel, the CBF safety filter over computed torque (cbf) chatters no more
    than the article''s law with the designed network: less high-frequency torque on every joint.'
  criteria:
  - kind: ordering
    lower: noise_cbf
    higher: noise_designed
    metric: hf_tau
    window:
      start_fraction: 0.5
  expected: reproduced
  note: 'hf_tau: mean-square torque above 10 Hz over the second half.'
- id: noise_ppc_chatters_less
  statement: 'Under sensor noise on the binding funnel, prescribed performance control (ppc) chatters no more than the article''s
    law with the designed network: less high-frequency torque on every joint.'
  criteria:
  - kind: ordering
    lower: noise_ppc
    higher: noise_designed
    metric: hf_tau
    window:
      start_fraction: 0.5
  expected: not_reproduced
  note: 'hf_tau: mean-square torque above 10 Hz over the second half.'
- id: planar2_slotine_li_beats_computed_torque
  statement: On planar2, after a 1 kg payload, Slotine-Li tracks better than computed torque on the same model, on both joints.
  criteria:
  - kind: ordering
    lower: planar2_slotine_li_payload
    higher: planar2_computed_torque_payload
    metric: rms_e1
    window: *id001
  expected: reproduced
  note: RMS |e1| from t = 4 s.
- id: planar2_tdc_beats_computed_torque
  statement: On planar2, after a 1 kg payload, time-delay control tracks better than computed torque on the same model, on
    both joints.
  criteria:
  - kind: ordering
    lower: planar2_tdc_payload
    higher: planar2_computed_torque_payload
    metric: rms_e1
    window: *id001
  expected: reproduced
  note: RMS |e1| from t = 4 s.
# The rest-to-rest task (issue 25's waypoints): the pick-and-place with a 5 kg payload carried from the grasp
# (2.5 s) to the release (6.5 s), configs/adaptive/conditions/pick_payload.yaml. Criteria written before these runs
# (commits "adaptive study: a rest-to-rest task ..." and "... the printed network as the network comparator"); the
# worst joint is compared (require: max) because the light wrist joints sit at the adaptive laws' discretisation
# floor on sin t (section 5 of docs/canon.md), which says nothing about the payload.
- id: pick_carry_slotine_li_beats_computed_torque
  statement: On the pick-and-place, while the 5 kg payload is carried (2.5-6.5 s), Slotine-Li's worst joint tracks
    better than computed torque's on the unchanged model.
  criteria:
  - kind: ordering
    lower: pick_payload_slotine_li
    higher: pick_payload_computed_torque
    metric: rms_e1
    require: max
    window: {start: 2.5, end: 6.5}
  expected: reproduced
  note: 'RMS |e1| over the carry, the largest over the joints: Slotine-Li 0.27 mrad (joint 4) against computed torque''s 10.2 mrad (joint 4).'
- id: pick_carry_tdc_beats_computed_torque
  statement: On the pick-and-place, while the 5 kg payload is carried (2.5-6.5 s), time-delay control's worst joint
    tracks better than computed torque's on the unchanged model.
  criteria:
  - kind: ordering
    lower: pick_payload_tdc
    higher: pick_payload_computed_torque
    metric: rms_e1
    require: max
    window: {start: 2.5, end: 6.5}
  expected: reproduced
  note: 'RMS |e1| over the carry, the largest over the joints: TDC 0.10 mrad (joint 1) against computed torque''s 10.2 mrad (joint 4).'
- id: pick_carry_tdc_beats_printed
  statement: On the pick-and-place, while the 5 kg payload is carried (2.5-6.5 s), time-delay control's worst joint
    tracks better than the article's law (printed network; the designed network's orbit centres need one reference
    for every joint).
  criteria:
  - kind: ordering
    lower: pick_payload_tdc
    higher: pick_payload_printed
    metric: rms_e1
    require: max
    window: {start: 2.5, end: 6.5}
  expected: reproduced
  note: 'RMS |e1| over the carry, the largest over the joints: TDC 0.10 mrad against the article''s law''s 31 mrad (joint 4).'
- id: pick_slotine_li_estimate_moves
  statement: Slotine-Li's estimate of the last link (where the payload sits) stays at the unloaded parameters
    (within 1 %) before the grasp and has moved from them by more than 5 % when the payload is put down.
  criteria:
  - kind: threshold
    run: pick_payload_slotine_li
    metric: param_err
    joints: [7]
    window: {start: 1.0, end: 2.5}
    op: <
    value: 0.01
  - kind: threshold
    run: pick_payload_slotine_li
    metric: param_err
    joints: [7]
    window: {start: 1.0, end: 6.5}
    op: '>'
    value: 0.05
  expected: reproduced
  note: 'param_err of link 7 (relative to the arm file''s parameters, which do not include the payload): 0.0004 at 2.5 s, 1.28 at 6.5 s.'
- id: pick_hold_slotine_li_recovers
  statement: After the release, Slotine-Li gives the payload up again - in the final hold at home (9-10 s) its worst
    joint errs at most twice as much as computed torque's, whose unchanged model is right again.
  criteria:
  - kind: ordering
    lower: pick_payload_slotine_li
    higher: pick_payload_computed_torque
    metric: max_e1
    require: max
    factor: 2.0
    window: {start: 9.0, end: 10.0}
  expected: not_reproduced
  note: 'max |e1| over the final hold, the largest over the joints: Slotine-Li 0.11 mrad (joint 1) against computed torque''s 0.039 mrad (2.9x): the estimate keeps part of the payload after the release.'
- id: pick_hold_quiet
  statement: In the final hold at home (9-10 s) Slotine-Li and time-delay control hold still with a torque that
    varies less than the article's law's (printed network) on every joint (the article's law fell into a limit cycle
    at rest on this task, docs/tasks.md).
  criteria:
  - kind: ordering
    lower: pick_payload_slotine_li
    higher: pick_payload_printed
    metric: tv_tau
    window: {start: 9.0, end: 10.0}
  - kind: ordering
    lower: pick_payload_tdc
    higher: pick_payload_printed
    metric: tv_tau
    window: {start: 9.0, end: 10.0}
  expected: reproduced
  note: 'total variation of the torque per second over the final hold: Slotine-Li at most 0.036 N m/s, TDC 0.080, the article''s law 23 000 N m/s on joint 2 (its limit cycle at rest).'
