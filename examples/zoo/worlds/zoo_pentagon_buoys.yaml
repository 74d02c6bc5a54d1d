# World for pentagon_survey: IIVC-like sea, two black and two orange buoys in its area.
name: zoo_pentagon_buoys
sea_state: iivc
description: two black and two orange buoys inside the pentagon, track-level perception
objects:
  - {id: 1, colour: black, x_m: 25.0, y_m: -8.0, role: hazard}
  - {id: 2, colour: orange, x_m: 35.0, y_m: 6.0, role: hazard}
  - {id: 3, colour: black, x_m: 47.0, y_m: -10.0, role: hazard}
  - {id: 4, colour: orange, x_m: 30.0, y_m: 15.0, role: hazard}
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
