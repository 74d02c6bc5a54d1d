# World 'zoo_slalom': IIVC-like sea; four orange obstacle balls placed by hand on the
# slalom line x = 0..150 m north of the origin, 27-30 m apart, each at most 0.8 m off
# the line; noisy tracks.
name: zoo_slalom
sea_state: iivc
description: 'four hand-placed orange obstacles on line x 0..150 m; noisy tracks'
objects:
  - {id: 1, colour: orange, x_m: 30.0, y_m: 0.5, role: obstacle}
  - {id: 2, colour: orange, x_m: 58.0, y_m: -0.8, role: obstacle}
  - {id: 3, colour: orange, x_m: 86.0, y_m: 0.3, role: obstacle}
  - {id: 4, colour: orange, x_m: 115.0, y_m: -0.4, role: obstacle}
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
