# World 'zoo_current': the IIVC-like sea with a strong current, 0.3 m/s flowing
# TOWARD 090 (east; degrees clockwise from north) with slow Gauss-Markov wander, and
# the iivc wind (3 m/s from 210). No balls. For the hold in a current.
name: zoo_current
sea_state: iivc
description: 'IIVC-like sea with a 0.3 m/s current toward east; no balls; noisy tracks'
current:
  speed_mps: 0.3
  toward_deg: 90.0
  speed_sigma_mps: 0.03
  direction_sigma_deg: 5.0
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
