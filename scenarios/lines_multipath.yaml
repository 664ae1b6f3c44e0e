# Survey lines over a deep transponder pair with the surface-reflected path switched on,
# attitude noise and correlated RTK errors: a harder case than the paper's.
# usbl validate --scenario scenarios/lines_multipath.yaml --out validation/lines_multipath
name: lines_multipath
description: lawn-mower lines over a transponder pair at 95/100 m depth, surface reflection (R = -0.9), attitude noise, correlated RTK errors
seed: 4242
sound_speed_mps: 1505.0
array:
  cross_spacing_m: 0.3
installation:
  heading_deg: -1.2
  pitch_deg: 0.8
  roll_deg: 1.5
  lever_arm_m: [0.5, 2.0, -3.0]
transponders:
  - id: A
    reply: {type: lfm, f_start_hz: 19000, f_end_hz: 23000, duration_s: 0.005}
    turnaround_s: 0.020
    position_enu_m: [10.0, 150.0, -95.0]
  - id: B
    reply: {type: lfm, f_start_hz: 25000, f_end_hz: 29000, duration_s: 0.005}
    turnaround_s: 0.020
    position_enu_m: [10.0, 150.0, -100.0]
pings:
  first_s: 0.05
  interval_s: 0.6
  count: 800
track:
  type: lines
  start_enu_m: [-150.0, 0.0]
  direction_deg: 0.0
  length_m: 300.0
  spacing_m: 60.0
  count: 6
  turn_radius_m: 20.0
  speed_mps: 2.5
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
noise:
  rms_fs: 0.002
  snr_db: 25
  reference_range_m: 200
propagation:
  surface_reflection: true
  surface_reflection_coefficient: -0.9
navigation:
  rate_hz: 25
  rtk: {horizontal_m: 0.010, horizontal_ppm: 1.0, vertical_m: 0.020, vertical_ppm: 1.0, base_enu_m: [0, 0, 0]}
  attitude_sigma_deg: {heading: 0.02, pitch: 0.01, roll: 0.01}
  correlation_time_s: 5.0
processing:
  max_range_m: 420
