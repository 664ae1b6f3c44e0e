# Configuration for the usbl plan example (docs/calibration.md, "Planning a calibration").
sound_speed_mps: 1500
array:
  elements_m:
    - [0.15, 0, 0]
    - [0, 0.15, 0]
    - [-0.15, 0, 0]
    - [0, -0.15, 0]
installation:
  heading_deg: 0
  pitch_deg: 0
  roll_deg: 0
  lever_arm_m: [0.4, 1.2, -2.5]
transponders:
  - id: T1
    reply: {type: lfm, f_start_hz: 20000, f_end_hz: 24000, duration_s: 0.004}
    turnaround_s: 0.01
    position_enu_m: [0, 0, -50]
  - id: T2
    reply: {type: lfm, f_start_hz: 27000, f_end_hz: 31000, duration_s: 0.004}
    turnaround_s: 0.012
    position_enu_m: [30, -20, -55]
pings:
  first_s: 0
  interval_s: 1
sound_velocity:
  profile_csv: svp.csv
  array_depth_m: 2.5
