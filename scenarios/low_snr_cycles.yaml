# Survey lines over a transponder at 40 m depth with the reply at about 14 dB after the
# matched filter on every ping (spreading and absorption off): below the ~26 dB the 0.3 m
# cross needs to resolve its cycles from one ping (docs/front-end.md, "Prior-aided cycles
# and the tracker"). Installation error, roll/pitch/yaw motion and RTK noise as at sea.
# usbl simulate --scenario scenarios/low_snr_cycles.yaml --out validation/low_snr_cycles
name: low_snr_cycles
description: lines over a transponder at 40 m depth, 14 dB post-matched-filter SNR per element on every ping
seed: 1714
sound_speed_mps: 1500.0
array:
  cross_spacing_m: 0.3
installation:
  heading_deg: 1.5
  pitch_deg: -1.0
  roll_deg: 1.0
  lever_arm_m: [0.3, 1.0, -1.5]
transponders:
  - id: T1
    reply: {type: lfm, f_start_hz: 12000, f_end_hz: 16000, duration_s: 0.005}
    turnaround_s: 0.010
    position_enu_m: [0.0, 0.0, -40.0]
pings:
  first_s: 0.05
  interval_s: 0.5
  count: 600
track:
  type: lines
  start_enu_m: [-20.0, -50.0]
  direction_deg: 0
  length_m: 100
  spacing_m: 20
  count: 3
  turn_radius_m: 10
  speed_mps: 2.0
  heading: along_track
motion:
  roll_amplitude_deg: 2.0
  roll_period_s: 8.0
  pitch_amplitude_deg: 1.0
  pitch_period_s: 6.0
  yaw_amplitude_deg: 1.0
  yaw_period_s: 15.0
  heave_amplitude_m: 0.3
  heave_period_s: 7.0
recording:
  sample_rate_hz: 48000
  sample_format: pcm16
  tail_s: 0.1
noise:
  rms_fs: 0.01
  snr_db: 14
  reference_range_m: 50
propagation:
  spherical_spreading: false
  absorption: false
  surface_reflection: false
navigation:
  rate_hz: 20
  rtk: {horizontal_m: 0.010, horizontal_ppm: 1.0, vertical_m: 0.020, vertical_ppm: 1.0, base_enu_m: [0, 0, 0]}
  attitude_sigma_deg: {heading: 0.02, pitch: 0.01, roll: 0.01}
processing:
  max_range_m: 150
