# Availability and wrong cycles against SNR: the paper's 0.3 m cross and its two 4 kHz chirps,
# surveyed transponders, navigation, and every reply at the same post-matched-filter SNR
# (spreading and absorption off, so noise.snr_db is the E/N0 of one element for every ping:
# truth.csv's expected_snr_db is the same on every row). tools/validation/cycle_snr_sweep.sh
# rewrites seed and noise.snr_db per point of the sweep and scores the fixes with
# tools/validation/cycle_score.py.
#   bash tools/validation/cycle_snr_sweep.sh build out/cycle_snr_sweep
name: cycle_snr_sweep
description: paper cross and chirps, transponders 30 m deep, five 160 m lines at 2 m/s, constant post-MF SNR per run
seed: 1700
sound_speed_mps: 1500.0
array:
  cross_spacing_m: 0.3
installation:
  heading_deg: 2.0
  pitch_deg: 2.0
  roll_deg: 2.0
  lever_arm_m: [0.3, 1.0, -1.5]
transponders:
  - id: T1
    reply: {type: lfm, f_start_hz: 12000, f_end_hz: 16000, duration_s: 0.005}
    turnaround_s: 0.010
    position_enu_m: [0.0, 0.0, -30.0]
  - id: T2
    reply: {type: lfm, f_start_hz: 17500, f_end_hz: 21500, duration_s: 0.005}
    turnaround_s: 0.010
    position_enu_m: [5.0, 5.0, -31.0]
pings:
  first_s: 0.05
  interval_s: 0.2                  # 140 m of slant range before the next ping's replies
  count: 2000
track:
  type: lines                      # 29-94 m slant range, 14-89 deg below the array plane
  start_enu_m: [-40.0, -80.0]
  direction_deg: 0
  length_m: 160
  spacing_m: 20
  count: 5
  turn_radius_m: 10
  speed_mps: 2.0
  heading: along_track
motion:
  roll_amplitude_deg: 2.0
  roll_period_s: 8.0
  pitch_amplitude_deg: 1.0
  pitch_period_s: 6.0
  heave_amplitude_m: 0.2
  heave_period_s: 7.0
recording:
  sample_rate_hz: 48000
  sample_format: pcm16
  tail_s: 0.1
noise:
  rms_fs: 0.01
  snr_db: 20                       # replaced by the sweep
  reference_range_m: 50
propagation:
  spherical_spreading: false
  absorption: false
  surface_reflection: false
navigation:
  rate_hz: 20
  rtk: {horizontal_m: 0.010, horizontal_ppm: 1.0, vertical_m: 0.020, vertical_ppm: 1.0, base_enu_m: [0, 0, 0]}
  attitude_sigma_deg: {heading: 0.01, pitch: 0.005, roll: 0.005}
processing:
  max_range_m: 140
