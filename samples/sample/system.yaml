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
    reply: {type: lfm, f_start_hz: 20000, f_end_hz: 24000, duration_s: 0.004, taper_fraction: 0.2}
    turnaround_s: 0.01
    position_enu_m: [5, -3, -60]
  - id: T2
    reply: {type: lfm, f_start_hz: 27000, f_end_hz: 31000, duration_s: 0.004, taper_fraction: 0.2}
    turnaround_s: 0.012
    position_enu_m: [-35, 20, -40]
pings:
  times_csv: pings.csv
processing:
  detection_threshold_db: 10
  min_snr_db: 15
