# World 'task1_iivc': missions/task1_path.yaml at sea, noisy track-level perception.
# Format: docs/simulator.md. Sea: the IIVC-like sea of worlds/iivc.yaml (current flows
# TOWARD, wind blows FROM, degrees clockwise from north). A world places only what is
# perceived; the course is the mission's.
name: task1_iivc
sea_state: iivc
description: 'Task 1: IIVC-like sea, noisy tracks, no balls'
current:
  speed_mps: 0.1
  toward_deg: 60.0
  speed_sigma_mps: 0.02
  direction_sigma_deg: 10.0
  time_constant_s: 300.0
wind:
  speed_mps: 3.0
  from_deg: 210.0
  gust_sigma_mps: 0.6
  gust_direction_sigma_deg: 10.0
  gust_time_constant_s: 2.0
waves:
  roll_rms_deg: 2.0
  pitch_rms_deg: 1.0
  period_s: 3.0
  components: 4
ins:
  rate_hz: 20.0
  position_sigma_m: 0.02
  velocity_sigma_mps: 0.02
  heading_sigma_deg: 0.5
  heading_bias_deg: 0.0
  yaw_rate_sigma_dps: 0.1
  attitude_sigma_deg: 0.1
  latency_s: 0.05
  dropout_rate_per_min: 0.0
  dropout_duration_s: 2.0
  dropouts: []
objects: []
perception:               # track-level noise through the real tracker
  mode: tracks
  range_m: 25.0
  rate_hz: 10.0
  detect_probability: 0.9
  position_sigma_m: 0.3
  colour_error_probability: 0.02
  false_alarms_per_frame: 0.05
  dropout_fraction: 0.05
  dropout_burst_s: 1.0
layout: {generator: none}  # Task 1 has no balls: five GPS waypoints only
