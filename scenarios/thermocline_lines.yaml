# Survey lines out to 3x the water depth over a transponder pair near the bottom of 100 m of
# water with a strong thermocline: 1530 m/s in the mixed layer down to 20 m, 1490 m/s by 40 m.
# Issue 9's validation (docs/sound-velocity.md): the calibration with ray bending against the
# same data processed along straight lines, and against scenarios/thermocline_lines_uniform.yaml
# (the same survey in uniform water) for the accuracy reference.
#   usbl validate --scenario scenarios/thermocline_lines.yaml --out validation/thermocline_lines
name: thermocline_lines
description: four 360 m lines at 90-270 m cross-track over transponders at 95/100 m depth (0.9-3.4x the depth horizontally), thermocline 1530 -> 1490 m/s between 20 and 40 m, 2 deg installation error per axis
seed: 9009
# The speed a processor without ray bending uses (system.yaml's sound_speed_mps): the
# sound-velocity probe at the transducer head, as most systems do; the rendering uses the profile.
sound_speed_mps: 1530.0
sound_velocity:
  profile:                 # depth below the surface (m), speed (m/s); linear in between
    - [0, 1530.0]
    - [20, 1530.0]         # mixed layer
    - [40, 1490.0]         # thermocline: -2 m/s per m
    - [120, 1491.3]        # pressure term below it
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
