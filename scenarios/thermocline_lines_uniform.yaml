# The uniform-water twin of scenarios/thermocline_lines.yaml: the same survey, noise, errors
# and seed in water of one speed (1500 m/s), the accuracy reference of issue 9's validation.
#   usbl validate --scenario scenarios/thermocline_lines_uniform.yaml --out validation/thermocline_lines_uniform
name: thermocline_lines_uniform
description: the survey of thermocline_lines in uniform water (1500 m/s), its accuracy reference
seed: 9009
sound_speed_mps: 1500.0
array:
  cross_spacing_m: 0.3
installation:
  heading_deg: 2.0
  pitch_deg: -1.8
  roll_deg: 2.2
  lever_arm_m: [0.5, 1.5, -3.5]
transponders:
  - id: A
    reply: {type: lfm, f_start_hz: 13000, f_end_hz: 17000, duration_s: 0.005}
    turnaround_s: 0.020
    position_enu_m: [0.0, 0.0, -95.0]
  - id: B
    reply: {type: lfm, f_start_hz: 18500, f_end_hz: 22500, duration_s: 0.005}
    turnaround_s: 0.020
    position_enu_m: [0.0, 0.0, -100.0]
pings:
  first_s: 0.05
  interval_s: 0.6            # round trip at 330 m is 0.45 s
  count: 2000
track:
  type: lines
  start_enu_m: [-270.0, -180.0]
  direction_deg: 0.0
  length_m: 360.0
  spacing_m: 180.0           # lines at east -270, -90, 90, 270 m
  count: 4
  turn_radius_m: 25.0
  speed_mps: 2.0
motion:
  roll_amplitude_deg: 3.0
  roll_period_s: 8.0
  pitch_amplitude_deg: 1.5
  pitch_period_s: 6.0
  yaw_amplitude_deg: 0.5
  yaw_period_s: 14.0
  heave_amplitude_m: 0.3
  heave_period_s: 7.0
recording:
  sample_rate_hz: 48000
  sample_format: pcm16
noise:
  rms_fs: 0.002
  snr_db: 25
  reference_range_m: 300
navigation:
  rate_hz: 25
  rtk: {horizontal_m: 0.010, horizontal_ppm: 1.0, vertical_m: 0.020, vertical_ppm: 1.0, base_enu_m: [0, 0, 0]}
  attitude_sigma_deg: {heading: 0.02, pitch: 0.01, roll: 0.01}
  correlation_time_s: 5.0
processing:
  max_range_m: 450
