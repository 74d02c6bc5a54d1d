# World 'zoo_survey_buoys': IIVC-like sea; three black and two orange buoys placed by hand in
# survey_hold's box, two of them beside its first lane; noisy tracks.
name: zoo_survey_buoys
sea_state: iivc
description: three black and two orange buoys in the survey box, track-level perception
objects:
  - {id: 1, colour: black, x_m: 18.0, y_m: -10.5, role: hazard}
  - {id: 2, colour: black, x_m: 30.0, y_m: 1.5, role: hazard}
  - {id: 3, colour: orange, x_m: 40.0, y_m: -4.0, role: hazard}
  - {id: 4, colour: black, x_m: 44.0, y_m: 8.0, role: hazard}
  - {id: 5, colour: orange, x_m: 25.0, y_m: -16.0, role: hazard}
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
