# Patrol 2 - three laps of a hexagon, one state per lap, then home.
# What it does: goes to the hexagon's first corner, then flies the closed hexagon
# (radius 20 m round (40, 0)) once in each of the states lap_1, lap_2 and lap_3, all
# three sharing one follow_path block through a YAML anchor (&hexagon / *hexagon) with
# `resume: false`, and goes home to the origin and stops there. The lap states make the
# lap count visible in the state curve and let a trigger act per lap.
# What it promises: three full laps (every corner reached three times, in order), back
# within 3 m of the origin, completed within 12 min, inside the geofence.
# Run: missionkit sim examples/zoo/missions/patrol_laps.yaml --world examples/zoo/worlds/zoo_open.yaml
version: 1
mission: zoo_patrol_laps
description: Three laps of a hexagon, one state per lap, then back to the origin.
origin: {lat: 22.0185, lon: 113.7120}

params:
  cruise: 1.5 m/s
  home: {x: 0, y: 0}
  hexagon:                       # radius 20 m round (40, 0); closed: first corner last
    - &first {x: 20.0, y: 0.0}
    - {x: 30.0, y: 17.32}
    - {x: 50.0, y: 17.32}
    - {x: 60.0, y: 0.0}
    - {x: 50.0, y: -17.32}
    - {x: 30.0, y: -17.32}
    - {x: 20.0, y: 0.0}

guidance:
  speed: $cruise
  victory_radius: 3 m

limits:
  time: 12 min
  geofence:
    - {x: -20, y: -40}
    - {x: 80, y: -40}
    - {x: 80, y: 40}
    - {x: -20, y: 40}

initial: ready
fault: home
states:
  ready:
    description: Waiting for the start command; thrusters at zero.
    action: stop
  transit:
    description: Go straight to the hexagon's first corner, where the laps start.
    action: {goto: {target: *first, arrive_radius: 3 m}}
  laps:
    description: The three laps; abort or the time limit from any lap sends the boat home.
    initial: lap_1
    states:
      lap_1:
        description: First lap of the hexagon.
        action:
          follow_path: &lap {waypoints: $hexagon, resume: false, corners: turn_in_place}
      lap_2:
        description: Second lap of the hexagon.
        action: {follow_path: *lap}
      lap_3:
        description: Third lap of the hexagon.
        action: {follow_path: *lap}
  home:
    description: Go straight back to the origin.
    action: {goto: {target: $home, arrive_radius: 3 m}}
  moored:
    description: At the origin; thrusters at zero.
    action: stop
    final: true

transitions:
  - {from: ready, to: transit, on: start}
  - {from: transit, to: laps, when: done}
  - {from: lap_1, to: lap_2, when: path_done}
  - {from: lap_2, to: lap_3, when: path_done}
  - {from: lap_3, to: home, when: path_done}
  - {from: home, to: moored, when: done}
  - {from: [transit, laps], to: home, on: abort}
  - {from: [transit, laps], to: home, on: time_limit}
  - {from: home, to: moored, on: time_limit}
