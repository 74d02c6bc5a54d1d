# World 'zoo_anchorage': IIVC-like sea; three black buoys moored by hand inside
# anchorage_survey's sweep area; noisy tracks.
name: zoo_anchorage
sea_state: iivc
description: three black buoys in the anchorage, track-level perception
objects:
  - {id: 1, colour: black, x_m: 25.0, y_m: 5.0, role: hazard}
  - {id: 2, colour: black, x_m: 45.0, y_m: 18.0, role: hazard}
  - {id: 3, colour: black, x_m: 60.0, y_m: 0.0, role: hazard}
perception:
  mode: tracks
  range_m: 25.0
  rate_hz: 10.0
  detect_probability: 0.9
  position_sigma_m: 0.3
  colour_error_probability: 0.02
  false_alarms_per_frame: 0.05
  dropout_fraction: 0.05
  dropout_burst_s: 1.0
