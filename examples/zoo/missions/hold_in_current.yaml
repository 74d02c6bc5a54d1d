# Hold in a current - station keeping for two minutes in a 0.3 m/s current.
# What it does: goes to the point (30, 0), then holds within 3 m of it for 120 s while
# the world (examples/zoo/worlds/zoo_current.yaml) pushes it east at 0.3 m/s (a fifth
# of the cruise speed; idle, the boat would drift 36 m in those 2 min), bow into the
# current (270 deg), then comes back to the origin and stops.
# What it promises: after the first 10 s of the hold, never more than 3 m from the hold
# point (the hold steers back once outside half the radius); home within 3 m; completed
# within 6 min; inside the geofence.
# Run: missionkit sim examples/zoo/missions/hold_in_current.yaml --world examples/zoo/worlds/zoo_current.yaml
version: 1
mission: zoo_hold_in_current
description: Hold position for two minutes in a 0.3 m/s current, then return to the origin.
origin: {lat: 22.0185, lon: 113.7120}

params:
  station: {x: 30, y: 0}
  home: {x: 0, y: 0}

guidance:
  speed: 1.2 m/s

limits:
  time: 6 min
  geofence:
    - {x: -20, y: -30}
    - {x: 60, y: -30}
    - {x: 60, y: 50}
    - {x: -20, y: 50}

initial: ready
fault: stopped
states:
  ready:
    description: Waiting for the start command; thrusters at zero.
    action: stop
  to_station:
    description: Go to the hold point.
    action: {goto: {target: $station, arrive_radius: 2 m}}
  hold_station:
    description: Keep within 3 m of the station, bow into the current.
    action: {hold: {position: $station, radius: 3 m, heading: 270 deg}}
  return:
    description: Back to the origin.
    action: {goto: {target: $home, arrive_radius: 3 m}}
  stopped:
    description: Finished; thrusters at zero.
    action: stop
    final: true

transitions:
  - {from: ready, to: to_station, on: start}
  - {from: to_station, to: hold_station, when: done}
  - {from: hold_station, to: return, when: "t_state > 2 min"}
  - {from: return, to: stopped, when: done}
  - {from: [to_station, hold_station, return], to: stopped, on: abort}
  - {from: [to_station, hold_station, return], to: stopped, on: time_limit}
