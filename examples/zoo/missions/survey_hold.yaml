# survey_hold: written after the zoo, from docs/missions.md and docs/plugins.md alone (issue 12's
# check on missions nobody tuned on). A lawn-mower survey of a 36 x 30 m box keeping 3 m
# from black and 2.5 m from orange buoys, then 90 s in state hold within 2.5 m of a point
# 45 m away (the transit counts against the 90 s), then home.
# Promises: no buoy nearer than its clearance; 97 % of the box swept; the hold radius kept.
version: 1
mission: survey_hold
description: Lawn-mower survey with keep-clear, then station keeping, then home.
origin: {lat: 22.0185, lon: 113.7120}

guidance:
  speed: 1.2 m/s
  lookahead: 3.5 m
  victory_radius: 2 m

keep_clear:
  - {colour: black, clearance: 3 m}
  - {colour: orange, clearance: 2.5 m}

limits:
  time: 15 min
  geofence:
    - {x: -15, y: -35}
    - {x: 70, y: -35}
    - {x: 70, y: 35}
    - {x: -15, y: 35}

initial: idle
states:
  idle:
    description: Waiting for start.
    action: stop
  survey:
    description: Sweep the box.
    action:
      lawnmower:
        area:
          - {x: 10, y: -18}
          - {x: 46, y: -18}
          - {x: 46, y: 12}
          - {x: 10, y: 12}
        footprint: 12 m
  station:
    description: Hold here for 90 s.
    action:
      hold: {position: {x: 55, y: 0}, radius: 2.5 m}
  home:
    description: Back to the start.
    action:
      goto: {target: {x: 0, y: 0}}
  done:
    description: Finished.
    action: stop
    final: true

transitions:
  - {from: idle, to: survey, on: start}
  - {from: survey, to: station, when: path_done}
  - {from: station, to: home, when: "t_state > 90 s"}
  - {from: home, to: done, when: done}
