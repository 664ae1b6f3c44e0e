# 96-200 m slant range with the surface-reflected path: two 352 m lines 94 and 114 m east of a
# transponder pair 20 / 25 m deep (94-200 m horizontally, depression 5-13 deg from the array
# 3 m down), so the surface image arrives 0.4-1.0 ms after the direct path, close to its
# matched-filter main lobe (1/B = 0.25 ms); the paper's 0.3 m cross and 4 kHz chirps,
# R = -0.9, 27 dB after the matched filter at 200 m (33 dB at 96 m). Scored by tools/validation/surface_reflection_run.sh.
name: surface_reflection_lines
description: two 352 m lines 94-114 m from transponders at 20/25 m depth (slant 96-200 m), surface reflection R = -0.9, 27 dB at 200 m
seed: 2003
sound_speed_mps: 1500.0
array:
  cross_spacing_m: 0.3
installation:
  heading_deg: 2.0
  pitch_deg: 2.0
  roll_deg: 2.0
  lever_arm_m: [0.5, 2.0, -3.0]
transponders:
  - id: T1
    reply: {type: lfm, f_start_hz: 12000, f_end_hz: 16000, duration_s: 0.005}
    turnaround_s: 0.020
    position_enu_m: [0.0, 0.0, -20.0]
  - id: T2
    reply: {type: lfm, f_start_hz: 17500, f_end_hz: 21500, duration_s: 0.005}
    turnaround_s: 0.020
    position_enu_m: [0.0, 0.0, -25.0]
pings:
  first_s: 0.05
  interval_s: 0.35                 # 240 m of slant range before the next ping's replies
  count: 1000
track:
  type: lines
  start_enu_m: [94.0, -176.0]
  direction_deg: 0
  length_m: 352
  spacing_m: 20
  count: 2
  turn_radius_m: 10
  speed_mps: 2.5
  heading: along_track
motion:
  roll_amplitude_deg: 4.0
  roll_period_s: 9.0
  pitch_amplitude_deg: 2.0
  pitch_period_s: 6.5
  yaw_amplitude_deg: 1.0
  yaw_period_s: 15.0
  heave_amplitude_m: 0.5
  heave_period_s: 8.0
recording:
  sample_rate_hz: 96000
  sample_format: pcm24
  tail_s: 0.1
noise:
  rms_fs: 0.002
  snr_db: 27                       # post-matched-filter E/N0 per element at 200 m
  reference_range_m: 200
propagation:
  spherical_spreading: true
  absorption: true
  surface_reflection: true
  surface_reflection_coefficient: -0.9
navigation:
  rate_hz: 25
  rtk: {horizontal_m: 0.010, horizontal_ppm: 1.0, vertical_m: 0.020, vertical_ppm: 1.0, base_enu_m: [0, 0, 0]}
  attitude_sigma_deg: {heading: 0.02, pitch: 0.01, roll: 0.01}
  correlation_time_s: 5.0
processing:
  max_range_m: 240
