# Search and mark (red) - lawn-mower sweep of a 40 x 40 m area, circle every red ball,
# keep clear of black balls.
# What it does: sweeps the square x 20..60 m, y -20..20 m on lanes 12 m apart
# (footprint 16 m, overlap 0.25) from its south-west corner; whenever a red ball is
# seen it approaches it and circles it on 6 points at 5 m (marking it rescued), then
# goes back to the lane it left; black balls (3 m) and red balls (2 m) are kept clear
# of by the engine's keep-clear filter whatever the state. Ends at the sweep's last
# corner and goes home. World: examples/zoo/worlds/zoo_search_red.yaml (2-3 red targets
# and 2-3 black hazards per seed in the sweep area).
# What it promises: every red ball circled (a full turn within 10 m); no hull contact
# with any ball and no near miss of a black one (hull within 1 m of it: the keep-clear
# circle is 3 m round the ball's centre, the hull reaches 1.25 m ahead of the boat's
# centre); the whole 40 x 40 m area swept; completed within 15 min; inside the geofence.
# Run: missionkit sim examples/zoo/missions/search_mark_red.yaml --world examples/zoo/worlds/zoo_search_red.yaml
version: 1
mission: zoo_search_mark_red
description: >
  Sweep a 40 x 40 m area on a lawn-mower path, circle every red ball found, keep clear
  of black balls, then go home.
origin: {lat: 22.0185, lon: 113.7120}

params:
  area:
    - {x: 20, y: -20}
    - {x: 60, y: -20}
    - {x: 60, y: 20}
    - {x: 20, y: 20}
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
    - {x: -20, y: -45}
    - {x: 85, y: -45}
    - {x: 85, y: 45}
    - {x: -20, y: 45}

initial: ready
fault: stopped
states:
  ready:
    description: Waiting for the start command; thrusters at zero.
    action: stop
  search:
    description: The search; abort or the time limit from any child sends the boat home.
    initial: to_lane
    states:
      to_lane:
        description: Join the lawn-mower path where the sweep stands.
        action:
          lawnmower: &sweep {area: $area, footprint: 16 m, overlap: 0.25, start_corner: 1}
      on_lane:
        description: Follow the lawn-mower path.
        action: {lawnmower: *sweep}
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
  - {from: to_lane, to: on_lane, when: "y_e < 3 m"}
  - {from: [to_lane, on_lane], to: to_ball, when: seen($target)}
  - {from: to_ball, to: to_lane, when: "lost($target) > 3 s"}
  - {from: to_ball, to: around_ball, when: "d_ball < 10 m"}
  - {from: around_ball, to: to_lane, when: arrived(6)}
  - {from: [to_lane, on_lane], to: home, when: path_done}
  - {from: home, to: stopped, when: done}
  - {from: search, to: home, on: abort}
  - {from: search, to: home, on: time_limit}
  - {from: home, to: stopped, on: time_limit}
