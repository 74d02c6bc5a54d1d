# World 'task3_sensors': task3_iivc's layout perceived through the synthetic camera
# (10 fps, 1280 x 720) and lidar (10 Hz) and the onboard pipelines.
# Format: docs/simulator.md. Sea: the IIVC-like sea of worlds/iivc.yaml (current flows
# TOWARD, wind blows FROM, degrees clockwise from north). A world places only what is
# perceived; the course is the mission's.
name: task3_sensors
sea_state: iivc
description: 'Task 3: seeded rescue balls; synthetic camera and lidar'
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
layout:                   # seeded per run (docs/simulator.md, Layouts); area from the mission
  generator: task3
  targets_min: 2          # yellow balls to circle
  targets_max: 3
  hazards_min: 2          # black balls to keep clear of
  hazards_max: 3
  hazard_colour: black
  area_margin_m: 3.0
  min_spacing_m: 8.0
  orbit_margin_m: 2.0     # black ball >= orbit radius + clearance + this from a yellow one
  start_clear_m: 10.0     # from the sweep's start corner
  geofence_margin_m: 2.0
