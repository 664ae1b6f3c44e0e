# The whole Eq. 31 budget checked through the real chain: the paper's cross (d = 0.3 m) with the
# 10-40 kHz sweep, the study's error sources drawn 100 times (the front end keeps the nominal
# array, sound speed and turnaround). docs/geometry.md reads the result.
# Reproduce: usbl geometry --design docs/geometry/paper_array_budget.yaml --out docs/figures/geometry/budget
sound_speed_mps: 1500
cross_spacings_m: [0.3]
replies:
  - {type: lfm, f_start_hz: 10000, f_end_hz: 40000, duration_s: 0.004}
snr_db: {min: 20, max: 50, step: 1}
errors:
  phase_sigma_rad: 0.01
  sound_speed_sigma_mps: 0.5
  time_sigma_s: 1.0e-5
  element_position_sigma_m: 0.0002
targets:
  - {horizontal_m: 100, depth_m: 100, azimuth_deg: 30}
  - {horizontal_m: 1000, depth_m: 100, azimuth_deg: 30}
monte_carlo:
  trials: 300
  snr_db: [30, 40, 50]
  range_m: 40
  seed: 3
  with_error_sources: true
  realisations: 100
recommendation:
  design_snr_db: 40
