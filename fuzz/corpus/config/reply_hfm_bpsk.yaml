sound_speed_mps: 1500.0
array:
  elements_m:
    - [ 0.15,  0.00, 0.0]
    - [ 0.00,  0.15, 0.0]
    - [-0.15,  0.00, 0.0]
    - [ 0.00, -0.15, 0.0]
installation:
  heading_deg: 2.0
  pitch_deg: -1.0
  roll_deg: 0.5
  lever_arm_m: [0.1, 0.2, -1.5]
transponders:
  - id: T1
    reply: {type: hfm, f_start_hz: 24000, f_end_hz: 20000, duration_s: 0.006, taper_fraction: 0.1}
    turnaround_s: 0.010
    position_enu_m: [0.0, 0.0, -10.0]
  - id: T2
    reply: {type: bpsk, f_hz: 19500, chip_rate_hz: 2000, mseq_degree: 5, mseq_taps: [5, 3]}
    turnaround_s: 0.012
  - id: T3
    reply: {type: bpsk, f_hz: 24000, chip_rate_hz: 4000, chips: [1, 1, 1, 1, 1, -1, -1, 1, 1, -1, 1, -1, 1]}
    turnaround_s: 0.014
pings:
  first_s: 0.05
  interval_s: 1.0
