# about: `missionkit validate --vessel`: a cruise speed and a plugin speed above the
# about: boat's top speed (warnings: the mission is valid, the boat cannot do it)
# boat: top_speed=3.45 turns=0.72:2.28,1.39:4.93,2.22:8.65
# expect: 13:10 too-fast
# expect: 21:77 too-fast
version: 1
mission: dash
description: Out to the buoy line and back, faster than the boat goes.
origin: {lat: 22.0185, lon: 113.7120}
params:
  sprint: 5 m/s
guidance:
  speed: 15 m/s
initial: out
states:
  out:
    description: Out to the buoy line.
    action: {follow_path: {waypoints: [{x: 0, y: 0}, {x: 40, y: 0}]}}
  back:
    description: Back, faster still.
    action: {follow_path: {waypoints: [{x: 40, y: 0}, {x: 0, y: 0}], speed: $sprint}}
  home:
    description: Stopped.
    action: stop
    final: true
transitions:
  - {from: out, to: back, when: path_done}
  - {from: back, to: home, when: path_done}
