# IIVC 2020 Task 3 - rescuing the drowning (paper section 3.5, Table 1, Table 2, Fig. 16).
# Yellow balls (drowning persons) and black balls (obstacles) lie at random in a
# rectangular area. The boat sweeps the area on a lawn-mower path whose lane spacing
# comes from the sensors' footprint, approaches every yellow ball it finds, circles
# it on 5 waypoints (anticlockwise when the ball is left of the path, clockwise when
# right) and goes back to the sweep where it left it. Black balls are kept clear of.
#
# States (Table 1)          Triggers (Table 2)
#   S0 Prepared/Finished      start command        S0 -> S1
#   S1 To Line                y_e < 3 m            S1 -> S2
#   S2 On Line                get ball location    S1, S2 -> S3
#   S3 To Ball                lost ball location   S3 -> S1
#   S4 Around Ball            d_ball < 10 m        S3 -> S4
#                             arrive waypoint 5    S4 -> S1
#                             arrive H             S2 -> S0
# The text's "start goes to S2" is S1 passed through at once when the boat starts
# on the line.
version: 1
mission: task3_rescue
description: >
  Sweep the rescue area on a lawn-mower path and circle every yellow ball found,
  keeping clear of black balls (Table 1 states S0-S4, Table 2 triggers).
origin: {lat: 22.0185, lon: 113.7120}

params:
  area:                                   # the incident rectangle, corners in order
    - {lat: 22.0187709, lon: 113.7118063}  # 30 m N, 20 m W of the origin
    - {lat: 22.0193128, lon: 113.7118063}  # 90 m N, 20 m W
    - {lat: 22.0193128, lon: 113.7121937}  # 90 m N, 20 m E
    - {lat: 22.0187709, lon: 113.7121937}  # 30 m N, 20 m E
  footprint: 16 m        # sea width the camera and lidar cover reliably on one lane
  cruise: 1.5 m/s
  on_line: 3 m           # S1 -> S2 threshold on the cross-track error
  engage: 10 m           # S3 -> S4 threshold on the distance to the ball
  lost_after: 3 s        # S3 -> S1 once the target has not been detected this long
  orbit_points: 5
  orbit_radius: 4 m

guidance:
  speed: $cruise
  lookahead: 3.8 m
  kp: 0.8
  ki: 0.05
  kd: 0.2
  victory_radius: 2 m

keep_clear:
  - {colour: black, clearance: 3 m}    # obstacles
  - {colour: yellow, clearance: 3 m}   # a person in the water is never run over (the
                                       # approach and the orbit aim outside this)

limits:
  time: 20 min
  geofence:
    - {x: -20, y: -40}
    - {x: 110, y: -40}
    - {x: 110, y: 40}
    - {x: -20, y: 40}

initial: S0
fault: S0                # a plugin that raises stops the boat and ends the mission here
states:
  S0:
    description: Prepared / finished - no control action, the actuators in zero position.
    action: stop
    final: true          # the mission has ended when it comes back here
  rescue:
    description: The rescue proper; abort or the time limit from any child returns to S0.
    initial: S1
    states:
      S1:
        description: To Line - join the lawn-mower path where the sweep stands.
        action:
          lawnmower: &sweep
            area: $area
            footprint: $footprint
            overlap: 0.25
            start_corner: 1
      S2:
        description: On Line - follow the lawn-mower path.
        action:
          lawnmower: *sweep
      S3:
        description: To Ball - perceive and approach the yellow ball in real time.
        action:
          approach: {colour: yellow}
      S4:
        description: Around Ball - plan and track 5 waypoints around the ball.
        action:
          orbit:
            colour: yellow
            points: $orbit_points
            radius: $orbit_radius
            direction: auto
            speed: 1.0 m/s      # slower than the sweep: a 4 m circle is tighter than the
                                # boat turns at 1.5 m/s

transitions:
  - {from: S0, to: rescue, on: start}                     # start command (enters S1)
  - {from: S1, to: S2, when: "y_e < $on_line"}            # y_e < 3 m
  - {from: [S1, S2], to: S3, when: seen(yellow)}          # get ball location
  - {from: S3, to: S1, when: "lost(yellow) > $lost_after"}  # lost ball location
  - {from: S3, to: S4, when: "d_ball < $engage"}          # d_ball < 10 m
  - {from: S4, to: S1, when: arrived($orbit_points)}      # arrive waypoint 5
  - {from: [S1, S2], to: S0, when: path_done}             # arrive H (also if the last
                                                          # ball lay at the sweep's end)
  - {from: rescue, to: S0, on: abort}
  - {from: rescue, to: S0, on: time_limit}
