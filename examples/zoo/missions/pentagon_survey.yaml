# Written from docs/missions.md alone (review check, 2026-12-22): an east-west survey of
# a five-sided area with buoys in it, then station keeping, then home.
version: 1
mission: pentagon_survey
description: Survey a pentagon east-west, keep off the buoys, hold, come home.
origin: {lat: 22.0185, lon: 113.7120}

guidance:
  speed: 1.3 m/s
  victory_radius: 2 m

keep_clear:
  - {colour: black, clearance: 3.5 m}
  - {colour: orange, clearance: 2 m}

limits:
  time: 15 min
  geofence:
    - {x: -10, y: -40}
    - {x: 80, y: -40}
    - {x: 80, y: 40}
    - {x: -10, y: 40}

initial: wait
states:
  wait:
    description: Thrusters at zero until the start command.
    action: stop
  survey:
    description: East-west lanes over the pentagon.
    action:
      lawnmower:
        area:
          - {x: 15, y: -20}
          - {x: 45, y: -25}
          - {x: 60, y: 0}
          - {x: 45, y: 22}
          - {x: 15, y: 18}
        footprint: 10 m
        direction: 90 deg
  keep:
    description: Hold within 3 m of the point for 60 s.
    action:
      hold: {position: {x: 65, y: 10}, radius: 3 m}
  back:
    description: Home.
    action:
      goto: {target: {x: 0, y: 0}}
  end:
    description: Done.
    action: stop
    final: true

transitions:
  - {from: wait, to: survey, on: start}
  - {from: survey, to: keep, when: path_done}
  - {from: keep, to: back, when: "t_state > 60 s"}
  - {from: back, to: end, when: done}
