# The 5-element pyramid of small commercial heads (a 3-D array: 4 elements at
# (+-0.0223, +-0.0223, -0.0147) m, one at (0, 0, 0.0588) m) against the paper's 0.3 m cross and
# a 0.063 m cross (the pyramid's square diagonal), all with the 20-24 kHz, 4 ms LFM reply.
# Reproduce: usbl geometry --design docs/geometry/pyramid_vs_cross.yaml --out docs/figures/geometry/pyramid
sound_speed_mps: 1500
cross_spacings_m: [0.063, 0.3]
arrays:
  - name: pyramid5
    elements_m:
      - [ 0.0223,  0.0223, -0.0147]
      - [-0.0223,  0.0223, -0.0147]
      - [-0.0223, -0.0223, -0.0147]
      - [ 0.0223, -0.0223, -0.0147]
      - [ 0.0,     0.0,     0.0588]
replies:
  - {type: lfm, f_start_hz: 20000, f_end_hz: 24000, duration_s: 0.004}
snr_db: {min: 5, max: 40, step: 1}         # post-matched-filter E/N0 of one element
errors:                                    # Eq. 31 sources (1 sigma)
  phase_sigma_rad: 0.01
  sound_speed_sigma_mps: 0.5
  time_sigma_s: 1.0e-5
  element_position_sigma_m: 0.0002
targets:                                   # first one drives the Monte Carlo
  - {horizontal_m: 100, depth_m: 100, azimuth_deg: 30}   # 45 deg depression
  - {horizontal_m: 10, depth_m: 100, azimuth_deg: 30}    # near nadir
  - {horizontal_m: 1000, depth_m: 100, azimuth_deg: 30}  # 5.7 deg depression: near the cross's plane
monte_carlo:
  trials: 300
  snr_db: [10, 15, 20, 25, 30]
  range_m: 40
  sample_rate_hz: 96000
  seed: 1
recommendation:
  design_snr_db: 25
  max_wrong_cycle_probability: 1.0e-3
