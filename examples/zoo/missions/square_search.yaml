# Expanding-square search (third-party plugin `expanding_square`) - find and circle red.
# What it does: an IAMSAR expanding-square search round the datum (40, 0): legs of 10,
# 10, 20, 20, 30, 30, 40 and 40 m, first north, each turning 90 deg to starboard, the
# sensors covering 16 m of sea on each leg as in Task 3 (the plugin in
# examples/plugins/zoo_search, installed with
# `pip install --no-deps -e examples/plugins/zoo_search`). Every red ball seen is
# approached and circled on 6 points at 5 m, then the search goes on from the leg it
# left; black balls (3 m) and red balls (2 m) are kept clear of. World:
# examples/zoo/worlds/zoo_search_red.yaml: the task3 layout puts 2-3 red and 2-3 black
# balls in the square the plugin declares (SweepsArea), clear of the datum.
# What it promises: every red ball circled (a full turn within 10 m); no hull contact
# with any ball and no near miss of a black one (hull within 1 m of it: the keep-clear
# circle is 3 m round the ball's centre, the hull reaches 1.25 m ahead of the boat's
# centre); 97 % of the declared square swept (within 8 m of the track); completed within
# 15 min; inside the geofence.
# Run: missionkit sim examples/zoo/missions/square_search.yaml --world examples/zoo/worlds/zoo_search_red.yaml
version: 1
mission: zoo_square_search
description: Expanding-square search round a datum; circle every red ball, avoid black ones.
origin: {lat: 22.0185, lon: 113.7120}

params:
  datum: {x: 40, y: 0}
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
    - {x: -20, y: -50}
    - {x: 100, y: -50}
    - {x: 100, y: 50}
    - {x: -20, y: 50}

initial: ready
fault: stopped
states:
  ready:
    description: Waiting for the start command; thrusters at zero.
    action: stop
  search:
    description: The search; abort or the time limit from any child send the boat home.
    initial: to_datum
    states:
      to_datum:
        description: Go to the datum, where the pattern starts.
        action: {goto: {target: $datum, arrive_radius: 2 m}}
      sweep:
        description: Fly the expanding square from the leg left.
        action:
          expanding_square:
            centre: $datum
            legs: 8
            spacing: 10 m
            footprint: 16 m
            first_course: 0 deg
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
  - {from: to_datum, to: sweep, when: done}
  - {from: [to_datum, sweep], to: to_ball, when: seen($target)}
  - {from: to_ball, to: sweep, when: "lost($target) > 3 s"}
  - {from: to_ball, to: around_ball, when: "d_ball < 10 m"}
  - {from: around_ball, to: sweep, when: arrived(6)}
  - {from: sweep, to: home, when: done}
  - {from: home, to: stopped, when: done}
  - {from: search, to: home, on: abort}
  - {from: search, to: home, on: time_limit}
  - {from: home, to: stopped, on: time_limit}
