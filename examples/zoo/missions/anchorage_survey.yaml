# anchorage_survey: written at the review of issue 14, from docs/ alone (the loops, the
# operator's part and return_home of docs/missions.md; lawnmower and hold of docs/plugins.md).
# A lawn-mower sweep of a 60 x 40 m anchorage keeping 4 m from three moored black buoys;
# then 90 s in state wait holding within 3 m of the pier head; then return_home (the start,
# no waypoint written for it); at the time limit from either, straight home.
# Promises: no buoy nearer than 4 m; 97 % of the anchorage swept; the hold radius kept;
# the run ends within 3 m of the start.
version: 1
mission: buoy_survey
description: Sweep the anchorage for debris keeping clear of the moored buoys, wait at the pier head, come home.
origin: {lat: 22.0185, lon: 113.7120}
guidance: {speed: 1.2 m/s, victory_radius: 3 m}
limits: {time: 20 min}
keep_clear:
  - {colour: black, clearance: 4 m}
initial: ready
states:
  ready:
    description: Waiting for the start.
    action: stop
  survey:
    description: Lawn-mower over the anchorage.
    action:
      lawnmower:
        area: [{x: 10, y: -10}, {x: 70, y: -10}, {x: 70, y: 30}, {x: 10, y: 30}]
        footprint: 10 m
  wait:
    description: Hold at the pier head for a minute.
    action:
      hold: {position: {x: 40, y: 50}, radius: 3 m}
  going_home:
    description: Back to the start.
    action: return_home
  finished:
    description: Home.
    action: stop
    final: true
transitions:
  - {from: ready, to: survey, on: start}
  - {from: survey, to: wait, when: path_done}
  - {from: wait, to: going_home, when: t_state > 90 s}
  - {from: going_home, to: finished, when: done}
  - {from: [survey, wait], to: going_home, on: time_limit}
