#!/usr/bin/env bash
# End-to-end Monte Carlo of a moving reference (scenarios/moving_reference.yaml: the
# transponder 16 m below a boat circling at 1.5 m/s, logged by 2 cm RTK GNSS in T1_track.csv):
# each seed is simulated, processed by the front end and calibrated by least squares (two
# passes, calibration_monte_carlo.sh), and every angle's error is compared with the accuracy
# target max(0.005 deg, 3 sigma) and with 2 sigma (the honesty of the reported sigma).
#   nice -n 10 bash tools/validation/moving_reference_monte_carlo.sh [BUILD_DIR] [OUT_DIR] [RUNS] [FIRST_SEED]
# Defaults: build, out/moving_reference_mc, 50 runs, seed 1. About 30 s per run on 2 shared cores.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$root/build}"
out="${2:-$root/out/moving_reference_mc}"
runs="${3:-50}"
first="${4:-1}"
# No noise options: `usbl calibrate`'s defaults, whose variance-component estimate fits every
# group's noise from the residuals (what a survey without tuning gets).
USBL_MC_SCENARIO="${USBL_MC_SCENARIO:-$root/scenarios/moving_reference.yaml}" \
USBL_MC_CALIBRATE_OPTIONS="${USBL_MC_CALIBRATE_OPTIONS-}" \
  bash "$root/tools/validation/calibration_monte_carlo.sh" "$build" "$out" "$runs" "$first"
/usr/bin/python3 - "$out/runs.csv" <<'PY'
import csv, sys
rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["method"] == "lsq"]
axes = ("heading", "pitch", "roll")
n = len(rows)
within_target = within2 = 0
worst_ratio = 0.0
for r in rows:
    for a in axes:
        e, s = abs(float(r["err_%s_deg" % a])), float(r["sigma_%s_deg" % a])
        within_target += e <= max(0.005, 3.0 * s)
        within2 += e <= 2.0 * s
        worst_ratio = max(worst_ratio, e / s)
print("moving reference, lsq: %d runs, %d axis errors; within max(0.005 deg, 3 sigma): %d (%.1f %%); "
      "within 2 sigma: %d (%.1f %%); largest error / sigma %.2f" % (
          n, 3 * n, within_target, 100.0 * within_target / (3 * n), within2, 100.0 * within2 / (3 * n), worst_ratio))
PY
