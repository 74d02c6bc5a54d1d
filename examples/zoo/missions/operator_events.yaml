# Operator events - a patrol that obeys the ground station: pause, resume, abort/return.
# What it does: on `start` it patrols two laps of a 40 x 30 m rectangle. `pause` (the
# ground station's MAV_CMD_DO_PAUSE_CONTINUE 0) takes it to `paused`, where it holds
# position (radius 3 m) wherever it was; `resume` takes it back to the patrol, which goes
# on from the leg it left (follow_path's `resume: true`). `abort` (or the 9 min time
# limit, or a geofence breach) from the patrol or the pause sends it home: straight back
# to the origin, then thrusters at zero. Home is also where it goes after the two laps.
# `missionkit sim` only ever sends `start`, so the events themselves are exercised by
# the scenarios in examples/zoo/scenarios/ (`missionkit test examples/zoo/scenarios/`).
# What it promises: no movement before `start`; while paused, within 3 m of where the
# pause arrived; after `resume`, the patrol goes on from the leg it left (no lap
# restarted); after `abort`, home within 3 m and stopped, never back on patrol;
# completed within 9 min in the simulator (no events); inside the geofence.
# Run: missionkit sim examples/zoo/missions/operator_events.yaml --world examples/zoo/worlds/zoo_open.yaml
version: 1
mission: zoo_operator_events
description: Patrol a rectangle; pause holds position, resume goes on, abort returns home.
origin: {lat: 22.0185, lon: 113.7120}

params:
  home: {x: 0, y: 0}
  laps:
    - &A {x: 10, y: -15}
    - &B {x: 50, y: -15}
    - &C {x: 50, y: 15}
    - &D {x: 10, y: 15}
    - *A
    - *B
    - *C
    - *D
    - *A

guidance:
  speed: 1.5 m/s
  victory_radius: 3 m

limits:
  time: 9 min
  geofence:
    - {x: -20, y: -40}
    - {x: 80, y: -40}
    - {x: 80, y: 40}
    - {x: -20, y: 40}

initial: ready
fault: stopped
states:
  ready:
    description: Waiting for the start command; thrusters at zero.
    action: stop
  patrol:
    description: Two laps of the rectangle; goes on from the leg left after a pause.
    action: {follow_path: {waypoints: $laps, resume: true}}
  paused:
    description: Paused by the operator - hold position where the pause arrived.
    action: {hold: {radius: 3 m}}
  return_home:
    description: Aborted, out of time or done - straight back to the origin.
    action: {goto: {target: $home, arrive_radius: 3 m}}
  stopped:
    description: Home (or a fault); thrusters at zero.
    action: stop
    final: true

transitions:
  - {from: ready, to: patrol, on: start}
  - {from: patrol, to: paused, on: pause}
  - {from: paused, to: patrol, on: resume}
  - {from: [patrol, paused], to: return_home, on: abort}
  - {from: [patrol, paused], to: return_home, on: time_limit}
  - {from: [patrol, paused], to: return_home, on: geofence}
  - {from: patrol, to: return_home, when: path_done}
  - {from: return_home, to: stopped, when: done}
  - {from: return_home, to: stopped, on: abort}
  - {from: return_home, to: stopped, on: time_limit}
