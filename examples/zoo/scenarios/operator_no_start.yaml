# zoo_operator_events: without `start` the boat never leaves `ready`.
mission: ../missions/operator_events.yaml
description: no start command; the mission stays in ready
duration: 1 min
events: []
expect:
  not_visited: [patrol, paused, return_home]
  final_state: ready
  finished: false
