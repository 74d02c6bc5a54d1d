# zoo_operator_events: aborted while paused: straight home, never back on patrol.
mission: ../missions/operator_events.yaml
description: pause at 40 s, abort at 70 s while paused; home and stopped
duration: 5 min
events:
  - {at: 0 s, send: start}
  - {at: 40 s, send: pause}
  - {at: 70 s, send: abort}
expect:
  sequence: [ready, patrol, paused, return_home, stopped]
  final_state: stopped
  finished: true
  within: 3 min
