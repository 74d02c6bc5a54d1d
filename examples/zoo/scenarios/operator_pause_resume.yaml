# zoo_operator_events: paused on the first lap, resumed, finishes both laps, goes home.
mission: ../missions/operator_events.yaml
description: pause at 30 s, resume at 60 s; the patrol goes on and ends at home
duration: 10 min
events:
  - {at: 0 s, send: start}
  - {at: 30 s, send: pause}
  - {at: 60 s, send: resume}
expect:
  sequence: [ready, patrol, paused, patrol, return_home, stopped]
  final_state: stopped
  finished: true
