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
    reply: {type: file, path: templates/t1.wav, channel: 2, taper_fraction: 0.05}
    turnaround_s: 0.010
pings:
  first_s: 0.05
  interval_s: 1.0
