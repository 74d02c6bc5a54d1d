# World 'zoo_search_red': IIVC-like sea; for each seed 2-3 red balls (targets: the
# colour of the mission's first orbit) and 2-3 black ones (hazards) drawn by the task3
# layout in the area of the mission's first sweep (a lawnmower, or a plugin action
# declaring SweepsArea); noisy tracks. Used by the red search and the plugin searches.
name: zoo_search_red
sea_state: iivc
description: 'seeded red targets and black hazards in the mission''s sweep area; noisy tracks'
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
  generator: task3
  targets_min: 2
  targets_max: 3
  hazards_min: 2
  hazards_max: 3
  hazard_colour: black
  area_margin_m: 3.0
  min_spacing_m: 8.0
  orbit_margin_m: 2.0
  start_clear_m: 10.0
  geofence_margin_m: 2.0
