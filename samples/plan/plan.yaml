# Candidate calibration patterns for samples/plan/system.yaml (docs/formats.md, "Plan file").
noise:
  direction_cosine_sigma: 2.0e-4
  slant_range_sigma_m: 0.01
  rtk_horizontal_sigma_m: 0.01
  rtk_vertical_sigma_m: 0.02
vessel:
  roll_motion_deg: 3
  pitch_motion_deg: 1.5
patterns:
  - name: line
    type: line
    length_m: 300
    heading_deg: 45
    passes: 2
    speed_mps: 2
    ping_interval_s: 1
  - name: cross
    type: crossing_lines
    length_m: 300
    heading_deg: 45
    crossing_angle_deg: 90
    passes: 2
  - name: circle
    type: circle
    radius_m: 80
    turns: 2
  - name: star
    type: star
    length_m: 300
    legs: 4
  - name: wander
    type: track
    navigation_csv: wander_nav.csv
    ping_interval_s: 1
