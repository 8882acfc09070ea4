# The joint-space tasks of issue 25 as claims: the article's law on a rest-to-rest pick-and-place inside a binding
# funnel, against the same law and funnel on sin t (docs/tasks.md, "The article's law on a rest-to-rest task").
# Judged by `tvblf reproduce --claims scenarios/examples/tasks/claims.yaml` (format: tvblf_cli/analysis/claims.py).
# The criteria were written from the statements; `expected` is the measured finding.

runs:
  pick_place_tvblf_nn: {scenario: pick_place.yaml}
  pick_place_computed_torque:
    scenario: pick_place.yaml
    overrides: ["controller={kind: computed_torque, kp: 400.0, kd: 40.0}"]
  fourier_computed_torque:
    scenario: fourier_excitation.yaml
    overrides: ["controller={kind: computed_torque, kp: 400.0, kd: 40.0}"]
    quick_duration: 10.0
  csv_replay_computed_torque:
    scenario: csv_replay.yaml
    overrides: ["controller={kind: computed_torque, kp: 400.0, kd: 40.0}"]
  funnel_rest_to_rest: {scenario: rest_to_rest_funnel.yaml}
  funnel_rest_to_rest_slow:
    scenario: rest_to_rest_funnel.yaml
    overrides: [trajectory.times.3=4.0, trajectory.times.6=8.0]
  funnel_sinusoid: {scenario: ../../constrained/runs/bind_tvblf_nn.yaml, overrides: [duration=10.0]}

figures:
  funnel: {runs: [funnel_rest_to_rest, funnel_rest_to_rest_slow], title: "tvblf_nn, rest-to-rest, binding funnel", figures: [band, torque]}

summary:
  window: {start: 2.0}
  metrics: [max_e1, rms_e1, min_margin, peak_tau, sat_fraction, tv_tau]

claims:
  - id: computed_torque_tracks_every_task
    statement: >
      Computed torque with a perfect model tracks the pick-and-place, the Fourier excitation and the CSV replay
      to better than 1 mrad on every joint after 1 s.
    criteria:
      - {kind: threshold, run: pick_place_computed_torque, metric: max_e1, window: {start: 1.0}, op: "<", value: 0.001}
      - {kind: threshold, run: fourier_computed_torque, metric: max_e1, window: {start: 1.0}, op: "<", value: 0.001}
      - {kind: threshold, run: csv_replay_computed_torque, metric: max_e1, window: {start: 1.0}, op: "<", value: 0.001}
    expected: reproduced

  - id: tvblf_nn_tracks_pick_place_as_sin_t
    statement: >
      The article's law tracks the pick-and-place by the standard of claim C1 of the article (max |e1| < 0.02 rad
      after 2 s on every joint).
    criteria:
      - {kind: threshold, run: pick_place_tvblf_nn, metric: max_e1, window: {start: 2.0}, op: "<", value: 0.02}
    expected: not_reproduced
    note: >
      Joint 4 reaches ~22 mrad: the task holds the arm away from q = 0, where the article's gains and centres
      were chosen for sin t.

  - id: funnel_kept_on_rest_to_rest
    statement: >
      The article's law keeps every joint inside the binding funnel (0.2 rad -> 1 mrad) for the whole
      rest-to-rest pick-and-place, dwells and restarts included.
    criteria:
      - {kind: threshold, run: funnel_rest_to_rest, metric: min_margin, window: {start: 0.0}, op: ">", value: 0.0}
    expected: reproduced

  - id: funnel_smooth_on_rest_to_rest
    statement: >
      Inside the binding funnel the article's law drives the rest-to-rest task without saturating any drive after
      the first 2 s, as it does on sin t.
    criteria:
      - {kind: threshold, run: funnel_sinusoid, metric: sat_fraction, window: {start: 2.0}, op: "<=", value: 0.0, require: max}
      - {kind: threshold, run: funnel_rest_to_rest, metric: sat_fraction, window: {start: 2.0}, op: "<=", value: 0.0, require: max}
    expected: not_reproduced
    note: >
      Leaving the pick and the place after their dwells (peak ddq_d 4.6 rad/s^2 on joint 2 inside a 1-1.5 mrad
      band) joint 2's torque swings between its limits; the position stays inside.

  - id: funnel_smooth_when_the_restarts_are_slower
    statement: >
      With the two fast moves after the dwells slowed from 0.5 s to 1 s, the article's law no longer saturates
      a drive in the rest-to-rest task inside the binding funnel: the reference's acceleration, not the stop,
      makes the barrier saturate.
    criteria:
      - {kind: threshold, run: funnel_rest_to_rest_slow, metric: sat_fraction, window: {start: 2.0}, op: "<=", value: 0.0, require: max}
      - {kind: threshold, run: funnel_rest_to_rest_slow, metric: min_margin, window: {start: 0.0}, op: ">", value: 0.0}
    expected: reproduced
