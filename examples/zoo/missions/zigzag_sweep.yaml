# Zig-zag sweep (third-party plugin `zigzag`) - search a 90 x 24 m corridor, circle red.
# What it does: goes to the sweep's first turning point (20, -12), then sweeps the
# corridor 12 m either side of the line (20, 0) -> (110, 0) in eight diagonal legs from
# edge to edge, pivoting at each turn (the plugin in examples/plugins/zoo_search),
# circles every red ball seen on 6 points at 5 m and goes back to the leg it left,
# keeping clear of black balls (3 m) and red balls (2 m); then goes home. World:
# examples/zoo/worlds/zoo_search_red.yaml: the task3 layout puts the balls in the
# corridor the plugin declares (SweepsArea).
# What it promises: every red ball circled (a full turn within 10 m); no hull contact
# with any ball and no near miss of a black one (hull within 1 m of it: the keep-clear
# circle is 3 m round the ball's centre, the hull reaches 1.25 m ahead of the boat's
# centre); 97 % of the corridor swept (within half the along-track turn spacing, 11.25
# m, of the track); completed within 15 min; inside the geofence.
# Run: missionkit sim examples/zoo/missions/zigzag_sweep.yaml --world examples/zoo/worlds/zoo_search_red.yaml
version: 1
mission: zoo_zigzag_sweep
description: Zig-zag sweep of a corridor; circle every red ball, keep clear of black ones.
origin: {lat: 22.0185, lon: 113.7120}

params:
  target: red
  home: {x: 0, y: 0}

guidance:
  speed: 1.5 m/s
  victory_radius: 2 m

keep_clear:
  - {colour: black, clearance: 3 m}
  - {colour: red, clearance: 2 m}

limits:
  time: 15 min
  geofence:
    - {x: -20, y: -40}
    - {x: 130, y: -40}
    - {x: 130, y: 40}
    - {x: -20, y: 40}

initial: ready
fault: stopped
states:
  ready:
    description: Waiting for the start command; thrusters at zero.
    action: stop
  search:
    description: The sweep; abort or the time limit from any child send the boat home.
    initial: to_start
    states:
      to_start:
        description: Go to the zig-zag's first turning point, on the corridor's west edge.
        action: {goto: {target: {x: 20, y: -12}, arrive_radius: 2 m}}
      sweep:
        description: Zig-zag from edge to edge along the corridor, from the leg left.
        action:
          zigzag:
            start: {x: 20, y: 0}
            end: {x: 110, y: 0}
            width: 24 m
            legs: 8
            corners: turn_in_place
      to_ball:
        description: Approach the red ball seen.
        action: {approach: {colour: $target}}
      around_ball:
        description: Circle the red ball on 6 points at 5 m; it is marked rescued.
        action:
          orbit: {colour: $target, points: 6, radius: 5 m, direction: auto, speed: 1.0 m/s}
  home:
    description: Back to the origin.
    action: {goto: {target: $home, arrive_radius: 3 m}}
  stopped:
    description: Finished; thrusters at zero.
    action: stop
    final: true

transitions:
  - {from: ready, to: search, on: start}
  - {from: to_start, to: sweep, when: done}
  - {from: [to_start, sweep], to: to_ball, when: seen($target)}
  - {from: to_ball, to: sweep, when: "lost($target) > 3 s"}
  - {from: to_ball, to: around_ball, when: "d_ball < 10 m"}
  - {from: around_ball, to: sweep, when: arrived(6)}
  - {from: sweep, to: home, when: path_done}
  - {from: home, to: stopped, when: done}
  - {from: search, to: home, on: abort}
  - {from: search, to: home, on: time_limit}
  - {from: home, to: stopped, on: time_limit}
