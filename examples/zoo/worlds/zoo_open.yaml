# World 'zoo_open': the IIVC-like sea (sea_state iivc: 0.1 m/s current toward 060,
# 3 m/s wind from 210, gusts, 2 deg roll) with no balls at all, noisy track-level
# perception. For the patrols, hold-then-go and the operator mission.
# Format: docs/simulator.md (sections merge over the named sea state field by field).
name: zoo_open
sea_state: iivc
description: 'IIVC-like sea, open water: no balls; noisy tracks'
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
  generator: none
