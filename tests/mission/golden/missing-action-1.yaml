# about: a leaf state without an `action`: the engine would tick nothing and send zero
# about: thrust without a word; a final leaf needs one too (`action: stop`)
# expect: 14:3 missing-action
# expect: 20:7 missing-action
version: 1
mission: harbour_patrol
description: Patrol two points of the harbour, then wait.
origin: {lat: 22.0185, lon: 113.7120}
initial: ready
states:
  ready:
    description: Wait for the start command with the thrusters at zero.
    action: stop
  waiting:
    description: The author meant to hold here and forgot the action.
  patrol:
    description: The patrol proper.
    initial: legs
    states:
      legs:
        description: Follow the legs (the action was left out).
  moored:
    description: Stopped at the last point.
    action: stop
    final: true

transitions:
  - {from: ready, to: waiting, on: start}
  - {from: waiting, to: patrol, on: resume}
  - {from: legs, to: moored, when: path_done}
  - {from: patrol, to: ready, on: abort}
