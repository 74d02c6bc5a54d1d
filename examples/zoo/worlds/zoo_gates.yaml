# World 'zoo_gates': IIVC-like sea; for each seed the task2 layout draws a start gate
# and an end gate of two green balls each (the colour of the mission's gate_center)
# across the mission's line A-B (its first follow_line): 6-8 m wide, centre within
# 0.5 m of the line, skewed up to 10 deg, 15-25 m from A and from B. `obstacles: 0`:
# without it the layout also places three obstacle balls, since the mission has no
# avoid action (docs/simulator.md: "3 without any"). Noisy tracks.
name: zoo_gates
sea_state: iivc
description: 'seeded green start and end gates across the mission''s line; noisy tracks'
objects: []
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
layout:
  generator: task2
  obstacles: 0
  gate_width_min_m: 6.0
  gate_width_max_m: 8.0
  gate_offset_max_m: 0.5
  gate_skew_max_deg: 10.0
  start_gate_min_m: 15.0
  start_gate_max_m: 25.0
  end_gate_min_m: 15.0
  end_gate_max_m: 25.0
  geofence_margin_m: 5.0
