# Perception settings of vessels/iivc_catamaran.yaml (the paper's 2.5 x 1.4 x 1.5 m boat).
# Kept out of the vessel file because its loader refuses unknown top-level keys;
# read with missionkit.perception.config.load_perception("vessels/iivc_catamaran.yaml").
# Lengths in metres, angles in radians (field names as CameraMounting / LidarConfig).
perception:
  camera:
    # calibration: calib/iivc_camera.yaml   # from `missionkit calibrate`, relative to vessels/
    hfov_rad: 1.7139          # 98.2 deg, paper 2.1.2 (taken as horizontal)
    image_width: 1280         # 720p, paper 2.1.2
    image_height: 720
    height_m: 1.5             # estimate: camera on the 1.5 m superstructure
    x_m: 0.6                  # estimate: forward of the reference point
    y_m: 0.0
    yaw_rad: 0.0              # looking ahead
    pitch_rad: -0.0873        # estimate: tilted 5 deg down
    roll_rad: 0.0
  colours:                    # the competition's 0.5 m painted balls (colours.py defaults)
    - {name: yellow, diameter_m: 0.5, hsv: [{h_min: 20, h_max: 34, s_min: 110, v_min: 70}]}
    - {name: red, diameter_m: 0.5, hsv: [{h_min: 172, h_max: 6, s_min: 120, v_min: 60}]}
    - {name: orange, diameter_m: 0.5, hsv: [{h_min: 9, h_max: 17, s_min: 140, v_min: 80}]}
    - {name: green, diameter_m: 0.5, hsv: [{h_min: 45, h_max: 80, s_min: 110, v_min: 50}]}
    - {name: black, diameter_m: 0.5, hsv: [{v_max: 45}]}
  vision:
    horizon_margin_rad: 0.08
    max_range_m: 80.0
  lidar:                      # 20-channel mechanical lidar, +8 .. -25 deg, 10 Hz (paper 2.1.2)
    lever_arm_m: [0.0, 0.0, -1.2]   # estimate: sensor head 1.2 m above the reference point
    mount_roll_rad: 0.0
    mount_pitch_rad: 0.0
    mount_yaw_rad: 0.0
    reference_height_m: 0.0   # INS reference at the waterline
    min_range_m: 1.5          # own hull (2.5 m long)
    max_range_m: 40.0
    ball_diameter_m: 0.5
    cloud_frame: flu          # PCD/PLY files (missionkit detect): x forward, y left, z up (REP 103)
