# Slalom - pass four obstacles on a 150 m line: left, right, left, then around.
# What it does: follows the line (0, 0) -> (150, 0) north; each time an orange ball is
# seen it leaves the line for an avoid action (3 m clearance) - the first ball passed
# on its left (ball to starboard), the second on its right, the third on its left, the
# fourth circled once clockwise - and rejoins the line (the shared follow_line plan)
# until its end. World: examples/zoo/worlds/zoo_slalom.yaml (four orange balls, 27-30 m
# apart, within 0.8 m of the line).
# What it promises: each obstacle gets its expected action, in order along the line
# (Task 2's rules: side of passing from the first forward pass, a full circle within
# 10 m for `around`); no hull contact; clearance to every ball above 1.5 m; completed
# within 8 min; inside the geofence.
# Run: missionkit sim examples/zoo/missions/slalom.yaml --world examples/zoo/worlds/zoo_slalom.yaml
version: 1
mission: zoo_slalom
description: Slalom along a line - pass four orange balls left, right, left, then circle one.
origin: {lat: 22.0185, lon: 113.7120}

params:
  A: {x: 0, y: 0}
  B: {x: 150, y: 0}
  colour: orange
  clearance: 3 m

guidance:
  speed: 1.5 m/s
  victory_radius: 3 m

limits:
  time: 8 min
  geofence:
    - {x: -20, y: -30}
    - {x: 170, y: -30}
    - {x: 170, y: 30}
    - {x: -20, y: 30}

initial: ready
fault: stopped
states:
  ready:
    description: Waiting for the start command; thrusters at zero.
    action: stop
  course:
    description: The slalom line; abort or the time limit stop the boat.
    initial: line_1
    states:
      line_1:
        description: On the line, looking for the first obstacle.
        action: {follow_line: &line {start: $A, end: $B}}
      pass_1:
        description: First obstacle - pass it on its left (ball to starboard).
        action: {avoid: {colour: $colour, side: left, clearance: $clearance}}
      line_2:
        description: Back on the line, looking for the second obstacle.
        action: {follow_line: *line}
      pass_2:
        description: Second obstacle - pass it on its right (ball to port).
        action: {avoid: {colour: $colour, side: right, clearance: $clearance}}
      line_3:
        description: Back on the line, looking for the third obstacle.
        action: {follow_line: *line}
      pass_3:
        description: Third obstacle - pass it on its left.
        action: {avoid: {colour: $colour, side: left, clearance: $clearance}}
      line_4:
        description: Back on the line, looking for the fourth obstacle.
        action: {follow_line: *line}
      pass_4:
        description: Fourth obstacle - by its left, then one full clockwise circle.
        action: {avoid: {colour: $colour, side: around, clearance: $clearance, speed: 1.0 m/s}}
      line_5:
        description: Back on the line to its end.
        action: {follow_line: *line}
  stopped:
    description: End of the line (or aborted); thrusters at zero.
    action: stop
    final: true

transitions:
  - {from: ready, to: course, on: start}
  - {from: line_1, to: pass_1, when: seen($colour)}
  - {from: pass_1, to: line_2, when: done}
  - {from: line_2, to: pass_2, when: seen($colour)}
  - {from: pass_2, to: line_3, when: done}
  - {from: line_3, to: pass_3, when: seen($colour)}
  - {from: pass_3, to: line_4, when: done}
  - {from: line_4, to: pass_4, when: seen($colour)}
  - {from: pass_4, to: line_5, when: done}
  - {from: line_5, to: stopped, when: done}
  - {from: course, to: stopped, on: abort}
  - {from: course, to: stopped, on: time_limit}
