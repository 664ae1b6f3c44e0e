# Small committed sample: 24 pings, two transponders, 4-element cross, 96 kHz PCM16.
# `usbl simulate --scenario samples/sample_scenario.yaml --out samples/sample` makes samples/sample/.
name: sample
description: vessel circling two transponders (one deep, one shallower) with roll and pitch; true installation 2/1.5/-1 deg
seed: 20261213
sound_speed_mps: 1500.0
array:
  cross_spacing_m: 0.3              # elements 1,3 at +-0.15 m on x, 2,4 at +-0.15 m on y
installation:                       # the TRUE installation (system.yaml gets zero angles)
  heading_deg: 2.0
  pitch_deg: 1.5
  roll_deg: -1.0
  lever_arm_m: [0.4, 1.2, -2.5]
transponders:
  - id: T1
    reply: {type: lfm, f_start_hz: 20000, f_end_hz: 24000, duration_s: 0.004}
    turnaround_s: 0.010
    position_enu_m: [5.0, -3.0, -60.0]
  - id: T2
    reply: {type: lfm, f_start_hz: 27000, f_end_hz: 31000, duration_s: 0.004}
    turnaround_s: 0.012
    position_enu_m: [-35.0, 20.0, -40.0]
pings:
  first_s: 0.05
  interval_s: 0.2
  count: 24
track:
  type: circle
  centre_enu_m: [0.0, 0.0]
  radius_m: 45.0
  speed_mps: 3.0
  heading: along_track
motion:
  roll_amplitude_deg: 3.0
  roll_period_s: 6.0
  pitch_amplitude_deg: 1.5
  pitch_period_s: 4.5
  heave_amplitude_m: 0.3
  heave_period_s: 5.0
recording:
  sample_rate_hz: 96000
  sample_format: pcm16
  tail_s: 0.05
noise:
  rms_fs: 0.002
  snr_db: 30                        # post-matched-filter SNR per element at the reference range
  reference_range_m: 80
propagation:
  spherical_spreading: true
  absorption: true                  # Thorp at each reply's centre frequency
  surface_reflection: false
navigation:
  rate_hz: 50
  rtk: {horizontal_m: 0.010, horizontal_ppm: 1.0, vertical_m: 0.020, vertical_ppm: 1.0, base_enu_m: [0, 0, 0]}
  attitude_sigma_deg: {heading: 0.01, pitch: 0.005, roll: 0.005}
