# World 'task3_demo': the IIVC-like sea of worlds/iivc.yaml with balls in the rescue
# area of missions/task3_rescue.yaml. Format: docs/simulator.md. Directions: current
# flows TOWARD, wind blows FROM, degrees clockwise from north. `missionkit sim` hands
# the objects to the engine as perfect tracks within 25 m of the boat (no camera or
# lidar model yet: that is the campaign issue's).
name: task3_demo
sea_state: iivc
description: 'Task 3 demo: two yellow balls, two black ones; 0.1 m/s current, 3 m/s wind'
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

objects:                  # what perception would find; positions in the local frame
  - {id: 1, colour: yellow, x_m: 55.0, y_m: -18.0}   # west of the first lane
  - {id: 2, colour: yellow, x_m: 72.0, y_m: 9.0}     # between lanes 3 and 4
  - {id: 3, colour: black, x_m: 45.0, y_m: -5.0}     # on lane 2
  - {id: 4, colour: black, x_m: 81.0, y_m: 12.5}     # near the second yellow ball: 9.6 m,
                                                      # past its 4 m orbit + 3 m clearance + 2 m
                                                      # (the layout generator's orbit_margin_m)
