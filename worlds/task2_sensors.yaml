# World 'task2_sensors': task2_iivc's layout perceived through the synthetic camera
# (10 fps, 1280 x 720) and lidar (10 Hz) and the onboard pipelines.
# Format: docs/simulator.md. Sea: the IIVC-like sea of worlds/iivc.yaml (current flows
# TOWARD, wind blows FROM, degrees clockwise from north). A world places only what is
# perceived; the course is the mission's.
name: task2_sensors
sea_state: iivc
description: 'Task 2: seeded gates and obstacles; synthetic camera and lidar'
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
perception:               # synthetic camera and lidar through the onboard pipelines
  mode: sensors
  camera_fps: 10.0
  camera_width_px: 1280
  camera_height_px: 720
  lidar_hz: 10.0
layout:                   # seeded per run (docs/simulator.md, Layouts); course from the mission
  generator: task2
  gate_width_min_m: 6.0   # two black balls straddling line A-B
  gate_width_max_m: 8.0
  gate_offset_max_m: 0.5  # gate centre off the line
  gate_skew_max_deg: 10.0
  start_gate_min_m: 15.0  # along the line from A
  start_gate_max_m: 25.0
  end_gate_min_m: 15.0    # along the line before B
  end_gate_max_m: 25.0
  obstacle_offset_max_m: 1.0
  obstacle_spacing_min_m: 25.0
  gate_clearance_m: 20.0
  geofence_margin_m: 5.0
