# The experiment of the paper's Section V (Tong et al. 2018), as a scenario:
# - installation error 2 deg in heading, pitch and roll;
# - four-element transceiver cross, diagonal element spacing d = 0.3 m;
# - dual transponders stacked vertically, transponder 1 at 10 m depth and transponder 2 at
#   11 m (dh = 1 m), at the LBL-surveyed horizontal position (0.02, 0.08) of Fig. 23;
# - 3500 fixes of transponder 1 along an arbitrary track, here five reciprocal 140 m lines
#   10 m apart, centred on the transponders (the transponder is seen ahead or astern, up to
#   20 m abeam, 8-90 deg below the array). The paper's Eq. 63 and 67 are derived for a
#   transponder on the vessel's x axis; on such lines its iteration converges as its Table 5
#   shows. (A random wander with the transponder at every bearing made it converge
#   geometrically, by a factor of about 0.55 per iteration, docs/calibration.md.)
# - RTK errors +-(10 mm + 1 ppm D) horizontal and +-(20 mm + 1 ppm D) vertical (1 sigma).
# Not given by the paper, chosen here (docs/simulator.md): the reply signals, sample rate,
# noise level, ship motion, lever arm and ping interval. Attitude noise is 0 because the paper
# lists no attitude error ("without considering other error terms"). The SNR, 50 dB after the
# matched filter at 60 m, is what the sonar equation gives a 190 dB re 1 uPa transponder
# against 65 dB/Hz of vessel noise at these ranges (154 - 65 + 10 log10(5 ms) = 66 dB), less
# a 16 dB margin; docs/calibration.md also reports the 30 dB case.
# usbl validate --scenario scenarios/paper_section_v.yaml --out validation/paper_section_v
name: paper_section_v
description: Tong et al. 2018 Section V - 2 deg installation error in each axis, d = 0.3 m, vertical transponder pair at 10/11 m, 3500 fixes, RTK errors
seed: 2018
sound_speed_mps: 1500.0
array:
  cross_spacing_m: 0.3
installation:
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
  count: 3500
track:
  type: lines
  start_enu_m: [-20.0, -70.0]      # first line runs north from here, the others to starboard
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
