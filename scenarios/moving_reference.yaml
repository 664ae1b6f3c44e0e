# A moving reference: the transponder hangs 15 m below a small boat that circles at 1.5 m/s
# with RTK GNSS (2 cm per axis, 10 Hz, logged in T1_track.csv beside system.yaml with its
# heading and sigma_m), while the vessel sails the paper's five reciprocal 140 m lines at 2 m/s
# over it. Everything else as scenarios/paper_section_v.yaml: 2 deg installation error in
# each axis, the 0.3 m cross, RTK errors of the vessel +-(10 mm + 1 ppm D) / +-(20 mm + 1 ppm D),
# 50 dB post-matched-filter SNR at 60 m. The calibration predicts the transducer at its reply
# time from the track (docs/calibration.md, "Moving references").
# tools/validation/moving_reference_monte_carlo.sh runs it end to end over many seeds.
name: moving_reference
description: transponder 15 m below a boat circling at 1.5 m/s with 2 cm RTK, vessel on five 140 m lines at 2 m/s, 2 deg installation error
seed: 1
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
    trajectory:
      type: circle
      centre_enu_m: [0.0, 0.0]
      radius_m: 20
      clockwise: false
      speed_mps: 1.5
      heading: along_track
      antenna_up_m: 1.0
      offset_m: [0.2, -0.4, -16.0]   # antenna to transducer in the boat's frame (x starboard, y bow, z up)
      gnss_sigma_m: 0.02
      gnss_rate_hz: 10
pings:
  first_s: 0.05
  interval_s: 0.2
  count: 2000
track:
  type: lines
  start_enu_m: [-20.0, -70.0]
  direction_deg: 0
  length_m: 140
  spacing_m: 10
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
  rms_fs: 0.001
  snr_db: 50
  reference_range_m: 60
propagation:
  spherical_spreading: true
  absorption: true
  surface_reflection: false
navigation:
  rate_hz: 20
  rtk: {horizontal_m: 0.010, horizontal_ppm: 1.0, vertical_m: 0.020, vertical_ppm: 1.0, base_enu_m: [0, 0, 0]}
  attitude_sigma_deg: {heading: 0.0, pitch: 0.0, roll: 0.0}
processing:
  max_range_m: 140
