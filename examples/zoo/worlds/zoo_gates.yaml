# World 'zoo_gates': IIVC-like sea; two gates of two green balls each, placed by
# hand on the line x = 0..120 m north of the origin (the mission's line), 7 m wide,
# the second one skewed 5 deg and 0.4 m off the line; noisy tracks.
name: zoo_gates
sea_state: iivc
description: 'two hand-placed green gates across line x 0..120 m; noisy tracks'
objects:
  - {id: 1, colour: green, x_m: 30.0, y_m: -3.5, role: gate}
  - {id: 2, colour: green, x_m: 30.0, y_m: 3.5, role: gate}
  - {id: 3, colour: green, x_m: 85.3, y_m: -3.1, role: gate}
  - {id: 4, colour: green, x_m: 84.7, y_m: 3.9, role: gate}
perception:               # track-level noise through the real tracker, as worlds/task3_iivc.yaml
  mode: tracks
  range_m: 25.0
  rate_hz: 10.0
  detect_probability: 0.9
  position_sigma_m: 0.3
  colour_error_probability: 0.02
  false_alarms_per_frame: 0.05
  dropout_fraction: 0.05
  dropout_burst_s: 1.0
