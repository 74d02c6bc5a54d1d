# about: `missionkit validate --vessel`: a 4 m orbit at the mission's 1.5 m/s, tighter
# about: than the boat turns at that speed (about 5.4 m); the same orbit at 1 m/s is fine
# boat: top_speed=3.45 turns=0.72:2.28,1.39:4.93,2.22:8.65
# expect: 19:7 too-tight
version: 1
mission: rescue_red
description: Circle the red ball, first at cruise speed, then slowly.
origin: {lat: 22.0185, lon: 113.7120}
guidance:
  speed: 1.5 m/s
initial: close_in
states:
  close_in:
    description: Head for the red ball.
    action: {approach: {colour: red}}
  fast_circle:
    description: Circle it at cruise speed.
    action:
      orbit:
        colour: red
        radius: 4 m
  slow_circle:
    description: Circle it again, slowly.
    action: {orbit: {colour: red, radius: 4 m, speed: 1.0 m/s}}
  done:
    description: Stopped.
    action: stop
    final: true
transitions:
  - {from: close_in, to: fast_circle, when: d_ball < 10 m}
  - {from: fast_circle, to: slow_circle, when: arrived(5)}
  - {from: slow_circle, to: done, when: arrived(5)}
