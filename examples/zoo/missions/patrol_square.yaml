# Patrol 1 - three laps of a 40 x 30 m rectangle in one follow_path.
# What it does: goes to corner A, then flies A -> B -> C -> D -> A three times
# (the corners written once with YAML anchors &A..&D and repeated with *A..*D, since
# the language has no `repeat`), turning in place at each corner (Algorithm 2), then
# stops at A (final state).
# What it promises: every one of the 13 waypoints reached in order within the 3 m
# victory radius, mean cross-track under 0.5 m, completion within 10 min, never outside
# the geofence.
# Run: missionkit sim examples/zoo/missions/patrol_square.yaml --world examples/zoo/worlds/zoo_open.yaml
version: 1
mission: zoo_patrol_square
description: Three laps of a 40 x 30 m rectangle, turning in place at every corner.
origin: {lat: 22.0185, lon: 113.7120}

params:
  cruise: 1.5 m/s
  laps:                        # three laps: corners written once, repeated by alias
    - &A {x: 10, y: -15}
    - &B {x: 50, y: -15}
    - &C {x: 50, y: 15}
    - &D {x: 10, y: 15}
    - *A
    - *B
    - *C
    - *D
    - *A
    - *B
    - *C
    - *D
    - *A

guidance:
  speed: $cruise
  victory_radius: 3 m

limits:
  time: 10 min
  geofence:
    - {x: -20, y: -40}
    - {x: 80, y: -40}
    - {x: 80, y: 40}
    - {x: -20, y: 40}

initial: ready
fault: done
states:
  ready:
    description: Waiting for the start command; thrusters at zero.
    action: stop
  transit:
    description: Go straight to corner A, where the laps start.
    action: {goto: {target: *A, arrive_radius: 3 m}}
  patrol:
    description: Three laps of the rectangle, pivoting at each corner.
    action:
      follow_path:
        waypoints: $laps
        corners: turn_in_place
        turn_threshold: 3 m
        heading_tolerance: 10 deg
  done:
    description: Laps done; thrusters at zero.
    action: stop
    final: true

transitions:
  - {from: ready, to: transit, on: start}
  - {from: transit, to: patrol, when: done}
  - {from: patrol, to: done, when: path_done}
  - {from: [transit, patrol], to: done, on: abort}
  - {from: [transit, patrol], to: done, on: time_limit}
