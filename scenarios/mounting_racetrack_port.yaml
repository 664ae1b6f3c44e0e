# The mirror of mounting_racetrack.yaml (docs/calibration.md "Any mounting"): the same
# system, rectangles and speed sailed counter-clockwise, so that the transponders are always
# to port. A standard or upside-down array sees them 7-34 deg below the vessel, as on the
# clockwise track; an array looking to port (sideways_port) sees them 16-90 deg off its plane.
# bash tools/validation/mounting_sweep.sh
name: mounting_racetrack_port
description: Section V system on a counter-clockwise double racetrack that keeps the transponders to port - the mirror of mounting_racetrack
seed: 2018
sound_speed_mps: 1500.0
array:
  cross_spacing_m: 0.3
installation:
  mounting: standard               # tools/validation/mounting_sweep.sh substitutes the others
  heading_deg: 2.0
  pitch_deg: 2.0
  roll_deg: 2.0
  lever_arm_m: [0.3, 1.0, -1.5]    # array acoustic centre 1.5 m below the RTK reference point
transponders:
  - id: T1
    reply: {type: lfm, f_start_hz: 12000, f_end_hz: 16000, duration_s: 0.005}
    turnaround_s: 0.010
    position_enu_m: [0.02, 0.08, -10.0]
  - id: T2
    reply: {type: lfm, f_start_hz: 17500, f_end_hz: 21500, duration_s: 0.005}
    turnaround_s: 0.010
    position_enu_m: [0.02, 0.08, -11.0]
pings:
  first_s: 0.05
  interval_s: 0.2                  # up to 140 m slant range before the next ping's replies
  count: 1720
track:
  type: waypoints
  # Counter-clockwise around the transponders, which stay to port on every leg: the outer
  # rectangle (35 m abeam) and then the inner one (15 m abeam), 688 m in all.
  points_enu_m: [[35, -70], [35, 70], [-35, 70], [-35, -70], [15, -50], [15, 50], [-15, 50], [-15, -50]]
  turn_radius_m: 8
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
  rms_fs: 0.001                    # leaves the closest replies (8 m) below full scale
  snr_db: 50                       # post-matched-filter SNR per element at 60 m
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
