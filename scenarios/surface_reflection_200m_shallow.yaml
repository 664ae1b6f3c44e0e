# 200 m slant range with the surface-reflected path arriving inside the direct path's
# matched-filter main lobe: the paper's 0.3 m cross and 4 kHz chirps, the vessel circling 200 m
# (horizontally) around a shallow transponder pair 10 / 15 m deep with the array 3 m down, so
# the surface image comes 0.2-0.3 ms after the direct path (the lobe is 1/B = 0.25 ms wide),
# from 4-5 deg above the horizon while the direct path comes from 2-3.5 deg below; tilted by
# the roll and pitch (4 and 2 deg) and the 2 deg installation, the array sees the two
# directions up to about 0.01 apart in cosine. Pressure-release surface, R = -0.9. 27 dB after
# the matched filter at 200 m. The deep twin is surface_reflection_200m.yaml.
# Scored by tools/validation/surface_reflection_run.sh (ok and wrong-cycle fractions).
name: surface_reflection_200m_shallow
description: circle of 200 m radius around transponders at 10/15 m depth (slant 200 m), surface reflection R = -0.9, 27 dB at 200 m
seed: 2004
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
    position_enu_m: [0.0, 0.0, -10.0]
  - id: T2
    reply: {type: lfm, f_start_hz: 17500, f_end_hz: 21500, duration_s: 0.005}
    turnaround_s: 0.020
    position_enu_m: [0.0, 0.0, -15.0]
pings:
  first_s: 0.05
  interval_s: 0.35                 # 240 m of slant range before the next ping's replies
  count: 1000
track:
  type: circle
  centre_enu_m: [0.0, 0.0]
  radius_m: 199.9
  clockwise: true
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
