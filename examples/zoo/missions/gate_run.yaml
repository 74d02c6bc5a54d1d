# Gate run - follow a 120 m line and cross two gates square through their middles.
# What it does: follows the line A (0, 0) -> B (120, 0) north; when both green balls of
# a gate are tracked it leaves the line for gate_center (5 m before the gate's middle,
# the middle, 5 m beyond), then rejoins the line; after the second gate it runs on to B
# and stops there. World: examples/zoo/worlds/zoo_gates.yaml (the task2 layout draws
# both gates for each seed: 6-8 m wide, 15-25 m from either end, skewed up to 10 deg).
# What it promises: each gate crossed between its two balls, northbound, within 1 m of
# its centre; never closer than 2 m to a green ball (keep-clear, hull to centre 2 m);
# no contact; completed within 6 min; inside the geofence.
# Run: missionkit sim examples/zoo/missions/gate_run.yaml --world examples/zoo/worlds/zoo_gates.yaml
version: 1
mission: zoo_gate_run
description: Follow line A-B and cross the two green gates on it through their middles.
origin: {lat: 22.0185, lon: 113.7120}

params:
  A: {x: 0, y: 0}
  B: {x: 120, y: 0}
  gate_colour: green

guidance:
  speed: 1.5 m/s
  victory_radius: 3 m

keep_clear:
  - {colour: green, clearance: 2 m}

limits:
  time: 6 min
  geofence:
    - {x: -20, y: -30}
    - {x: 140, y: -30}
    - {x: 140, y: 30}
    - {x: -20, y: 30}

initial: ready
fault: stopped
states:
  ready:
    description: Waiting for the start command; thrusters at zero.
    action: stop
  course:
    description: Line A-B and its two gates; abort or the time limit stop the boat.
    initial: to_gate_1
    states:
      to_gate_1:
        description: Follow the line until both balls of the first gate are tracked.
        action: {follow_line: &line {start: $A, end: $B}}
      gate_1:
        description: Cross the first gate square through its middle.
        action: {gate_center: &gate {colour: $gate_colour, min_width: 4 m, max_width: 12 m}}
      to_gate_2:
        description: Back on the line until both balls of the second gate are tracked.
        action: {follow_line: *line}
      gate_2:
        description: Cross the second gate square through its middle.
        action: {gate_center: *gate}
      to_B:
        description: Back on the line to its end, B.
        action: {follow_line: *line}
  stopped:
    description: At B (or aborted); thrusters at zero.
    action: stop
    final: true

transitions:
  - {from: ready, to: course, on: start}
  - {from: to_gate_1, to: gate_1, when: "tracked($gate_colour) >= 2"}
  - {from: gate_1, to: to_gate_2, when: done}
  - {from: to_gate_2, to: gate_2, when: "tracked($gate_colour) >= 2"}
  - {from: gate_2, to: to_B, when: done}
  - {from: to_B, to: stopped, when: done}
  - {from: course, to: stopped, on: abort}
  - {from: course, to: stopped, on: time_limit}
