# Hold then go - station keeping for a minute, then a three-leg path, then hold again.
# What it does: holds within 3 m of the point (15, 0) facing north-east (045 deg) for
# 60 s of the IIVC-like sea (0.1 m/s current, 3 m/s wind), then follows a dog-leg path
# (15, 0) -> (45, 0) -> (45, 30) -> (15, 30), then keeps station at its end (radius 4 m)
# for 30 s and stops. A goto brings the boat to the hold point first, so the hold
# starts on it rather than on the origin.
# What it promises: after the first 10 s of the hold, never more than 3 m from the hold
# point; every waypoint of the path in order; completed within 8 min; inside the
# geofence.
# Run: missionkit sim examples/zoo/missions/hold_then_go.yaml --world examples/zoo/worlds/zoo_open.yaml
version: 1
mission: zoo_hold_then_go
description: Hold position for 60 s, follow a three-leg path, hold at its end, stop.
origin: {lat: 22.0185, lon: 113.7120}

params:
  station: &station {x: 15, y: 0}
  hold_for: 60 s
  path:
    - *station
    - {x: 45, y: 0}
    - {x: 45, y: 30}
    - &end {x: 15, y: 30}

guidance:
  speed: 1.5 m/s
  victory_radius: 3 m

limits:
  time: 8 min
  geofence:
    - {x: -20, y: -30}
    - {x: 70, y: -30}
    - {x: 70, y: 60}
    - {x: -20, y: 60}

initial: ready
fault: stopped
states:
  ready:
    description: Waiting for the start command; thrusters at zero.
    action: stop
  to_station:
    description: Go to the hold point.
    action: {goto: {target: $station, arrive_radius: 2 m}}
  station_keeping:
    description: Hold within 3 m of the station, bow to 045.
    action: {hold: {position: $station, radius: 3 m, heading: 45 deg}}
  go:
    description: Follow the dog-leg path from the station.
    action: {follow_path: {waypoints: $path, corners: turn_in_place}}
  at_end:
    description: Keep station at the end of the path for 30 s.
    action: {hold: {position: *end, radius: 4 m}}
  stopped:
    description: Finished; thrusters at zero.
    action: stop
    final: true

transitions:
  - {from: ready, to: to_station, on: start}
  - {from: to_station, to: station_keeping, when: done}
  - {from: station_keeping, to: go, when: "t_state > $hold_for"}
  - {from: go, to: at_end, when: path_done}
  - {from: at_end, to: stopped, when: "t_state > 30 s"}
  - {from: [to_station, station_keeping, go, at_end], to: stopped, on: abort}
  - {from: [to_station, station_keeping, go, at_end], to: stopped, on: time_limit}
