# The paper's array (4-element cross, d = 0.3 m between elements 1-3 and 2-4) over reply bands
# from 10 to 40 kHz, against a 0.1 m cross and a 5-element ring of 0.15 m radius (same aperture).
# Reproduce: usbl geometry --design docs/geometry/paper_array.yaml --out docs/figures/geometry
sound_speed_mps: 1500
cross_spacings_m: [0.1, 0.3]
arrays:                                    # any planar layout: a 5-element ring of the same aperture
  - name: pentagon_r0.15m
    elements_m:
      - [ 0.15000,  0.00000, 0.0]
      - [ 0.04635,  0.14266, 0.0]
      - [-0.12135,  0.08817, 0.0]
      - [-0.12135, -0.08817, 0.0]
      - [ 0.04635, -0.14266, 0.0]
replies:                                   # 4 ms LFM sweeps, Tukey taper 0.2
  - {type: lfm, f_start_hz: 10000, f_end_hz: 14000, duration_s: 0.004}
  - {type: lfm, f_start_hz: 20000, f_end_hz: 24000, duration_s: 0.004}
  - {type: lfm, f_start_hz: 36000, f_end_hz: 40000, duration_s: 0.004}
  - {type: lfm, f_start_hz: 10000, f_end_hz: 40000, duration_s: 0.004}   # the whole band
snr_db: {min: 5, max: 40, step: 1}         # post-matched-filter E/N0 of one element
errors:                                    # Eq. 31 sources (1 sigma)
  phase_sigma_rad: 0.01                    # channel phase mismatch after calibration
  sound_speed_sigma_mps: 0.5
  time_sigma_s: 1.0e-5
  element_position_sigma_m: 0.0002
targets:                                   # transponder positions of interest (first one drives the Monte Carlo)
  - {horizontal_m: 100, depth_m: 100, azimuth_deg: 30}
  - {horizontal_m: 1000, depth_m: 100, azimuth_deg: 30}   # the paper's Table 1-3 geometry
  - {horizontal_m: 8, depth_m: 10, azimuth_deg: 30}       # the paper's Section V trial
monte_carlo:
  trials: 300
  snr_db: [8, 10, 12, 15, 20, 25, 30, 35]
  range_m: 40
  sample_rate_hz: 96000
  seed: 1
recommendation:
  design_snr_db: 20
  max_wrong_cycle_probability: 1.0e-3
