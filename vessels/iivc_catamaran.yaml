# A 2.5 m x 1.4 m twin-thruster catamaran like the paper's boat (section 2.1.1: two
# buoyancy tanks with one thruster each, 2.5 x 1.4 x 1.5 m). No model of that boat is
# published, so this is Fossen's Otter (vessels/otter.yaml, REFERENCE.md) Froude-scaled
# by the length ratio s = 2.5 / 2.0 = 1.25:
#   lengths ~ s, masses ~ s^3, yaw inertias ~ s^5, times ~ s^0.5, speeds ~ s^0.5,
#   linear surge/sway damping (force per speed) ~ s^2.5, linear yaw damping ~ s^4.5,
#   the quadratic yaw factor (seconds) ~ s^0.5, thrust coefficients ~ s^3 at the same
#   propeller speeds (so full thrust ~ s^3 and top speed ~ s^0.5 x 3.08 = 3.45 m/s;
#   it does 2 m/s with symmetric commands of about 0.76).
# The real beam (1.4 m) is kept for documentation; the propeller arm is s x 0.395 m
# rounded to 0.50 m (the thrusters sit in the two buoyancy tanks).
name: iivc_catamaran
length_m: 2.5                  # paper 2.1.1
beam_m: 1.4                    # paper 2.1.1
draft_m: 0.244                 # 0.195 x s
mass_kg: 156.25                # 80 x s^3
cg_x_m: 0.191                  # 0.153 x s
inertia_z_cg_kgm2: 46.08       # 15.10 x s^5
added_mass_surge_kg: 10.74     # 5.5 x s^3
added_mass_sway_kg: 161.13     # 82.5 x s^3
added_mass_yaw_kgm2: 78.34     # 25.67 x s^5
damping_surge_nspm: 135.47     # 77.55 x s^2.5
damping_sway_nspm: 283.88      # 162.5 x s^2.5
damping_yaw_nmsprad: 116.42    # 42.65 x s^4.5
yaw_quadratic_factor: 11.18    # 10 x s^0.5
crossflow_drag_coefficient: 1.0  # as the Otter
water_density_kgpm3: 1026.0    # sea water
propeller_arm_m: 0.50          # 0.395 x s, rounded
thrust_coeff_forward: 0.02164  # 0.01108 x s^3
thrust_coeff_reverse: 0.01259  # 0.006445 x s^3
n_max_radps: 103.9             # same propeller speeds as the Otter
n_min_radps: -101.7
propeller_time_constant_s: 0.11  # 0.1 x s^0.5
# Windage (estimate): ~0.5 m of hull and cabin above water, masts for camera and lidar.
wind_area_frontal_m2: 0.70     # estimate: 1.4 m x 0.5 m
wind_area_lateral_m2: 1.25     # estimate: 2.5 m x 0.5 m
wind_centre_x_m: 0.10          # estimate: masts slightly forward
wind_drag_coefficient: 1.0     # estimate: bluff body
# Steady surge speed for symmetric commands (left = right = command), calm water,
# computed with this model by benchmarks/bench_vessel.py --speed-table and
# checked by tests/sim/test_vessel_files.py.
speed_table:   # [command, steady surge speed m/s]
  - [-1.0, -1.922]
  - [-0.9, -1.557]
  - [-0.8, -1.230]
  - [-0.7, -0.942]
  - [-0.6, -0.692]
  - [-0.5, -0.481]
  - [-0.4, -0.308]
  - [-0.3, -0.173]
  - [-0.2, -0.077]
  - [-0.1, -0.019]
  - [0.0, 0.000]
  - [0.1, 0.034]
  - [0.2, 0.138]
  - [0.3, 0.310]
  - [0.4, 0.552]
  - [0.5, 0.862]
  - [0.6, 1.242]
  - [0.7, 1.690]
  - [0.8, 2.207]
  - [0.9, 2.794]
  - [1.0, 3.449]

# How missionkit runs on this boat (`missionkit run MISSION --vessel this-file`): the
# paper's wiring (section 2.2): the INS over RS232 to the embedded computer's serial
# server, which maps it to TCP 4001; the MQTT broker on the embedded computer; the
# ground station over the wireless bridge. The addresses are the boat's LAN; against
# `missionkit lowlevel-sim` on this computer give `--ins 127.0.0.1:4001 --broker
# 127.0.0.1:1883` (docs/onboard.md).
onboard:
  ins: {host: 192.168.1.20, port: 4001}    # serial server of the embedded computer
  mqtt:
    host: 192.168.1.20                     # the broker on the embedded computer
    port: 1883
    battery_topic: /Battery                # the batteries' voltage (ASCII volts)
  gcs:
    endpoint: udpin:0.0.0.0:14550          # QGroundControl / MAVProxy over the bridge
    timeout_s: 5
  failsafe:
    nav_timeout_s: 0.5
    gcs_lost: hold                         # keep station, clear of keep_clear objects
    low_battery_v: 22.0                    # 6S packs (25.2 V full, 21.0 V empty): ~25 % left
    low_battery: return
    return_to: start
  battery: {full_v: 25.2, empty_v: 21.0}   # the charge the ground station shows (linear)
  output: ctrl
  require_arming: true
  log_dir: runs
