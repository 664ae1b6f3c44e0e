#!/usr/bin/env bash
# End-to-end Monte Carlo of the calibration: the paper Section V scenario simulated
# with N seeds (noise, RTK errors and motion phases differ), each recording processed by the
# front end and calibrated by least squares, twice (the second pass processes with the first
# pass's angles; USBL_MC_PASS=1 reports the first). Prints per-run errors and sigmas (CSV) and a
# summary: RMS error, largest error, runs within 0.003 deg, errors within 2 sigma.
#   bash tools/validation/calibration_monte_carlo.sh [BUILD_DIR] [OUT_DIR] [RUNS] [FIRST_SEED]
# Defaults: build, out/calibration_mc, 100 runs, seed 1. 12-40 s per run on 2 shared cores.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$root/build}"
out="${2:-$root/out/calibration_mc}"
runs="${3:-100}"
first="${4:-1}"
usbl="$build/apps/usbl"
[ -x "$usbl" ] || { echo "calibration_monte_carlo: $usbl not found (build first)" >&2; exit 1; }
scenario="${USBL_MC_SCENARIO:-$root/scenarios/paper_section_v.yaml}"
# The noise options of `usbl calibrate` (priors of its variance-component estimate); set
# USBL_MC_CALIBRATE_OPTIONS (empty for the command's defaults) to change them.
calibrate_options="${USBL_MC_CALIBRATE_OPTIONS---direction-noise snr --range-sigma 0.002}"
mkdir -p "$out"
csv="$out/runs.csv"
echo "seed,method,err_heading_deg,err_pitch_deg,err_roll_deg,sigma_heading_deg,sigma_pitch_deg,sigma_roll_deg,h_after_rms_m" > "$csv"
for ((i = 0; i < runs; ++i)); do
  seed=$((first + i))
  dir="$out/seed$seed"
  mkdir -p "$dir"
  sed "s/^seed: .*/seed: $seed/" "$scenario" > "$dir/scenario.yaml"
  "$usbl" simulate --scenario "$dir/scenario.yaml" --out "$dir/sim" > "$dir/simulate.log" 2>&1
  # Two passes, as a survey does: the moving-array correction rotates the array's 5 mm of
  # travel during half a reply with the configured installation, so the first pass (zero
  # angles) leaves a 0.17 mm error per fix (docs/calibration.md); the second pass processes
  # with the first pass's angles.
  cfg="$dir/sim/system.yaml"
  for pass in 1 2; do
    "$usbl" process --config "$cfg" --wav "$dir/sim/recording.wav" --nav "$dir/sim/nav.csv" \
      --out "$dir/fixes_pass$pass.csv" > "$dir/process_pass$pass.log" 2>&1
    "$usbl" calibrate --config "$cfg" --fixes "$dir/fixes_pass$pass.csv" --nav "$dir/sim/nav.csv" \
      --method lsq $calibrate_options --report "$dir/calib_pass$pass.json" \
      --write-config "$dir/system_pass$pass.yaml" > "$dir/calibrate_pass$pass.log" 2>&1
    cfg="$dir/system_pass$pass.yaml"
  done
  rm -f "$dir/sim/recording.wav"
  cp "$dir/calib_pass${USBL_MC_PASS:-2}.json" "$dir/calib.json"
  python3 - "$dir/calib.json" "$dir/sim/truth.json" "$seed" >> "$csv" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
truth = json.load(open(sys.argv[2]))
t = truth.get("installation", truth)
true = [t.get(k, 2.0) for k in ("heading_deg", "pitch_deg", "roll_deg")]
for name, m in d["methods"].items():
    if m.get("status") != "ok":
        continue
    e = [m[k] - v for k, v in zip(("heading_deg", "pitch_deg", "roll_deg"), true)]
    s = [m["sigma_" + k] for k in ("heading_deg", "pitch_deg", "roll_deg")]
    print(",".join([sys.argv[3], name] + ["%.7f" % v for v in e + s] + ["%.5f" % m.get("horizontal_error_after_rms_m", float("nan"))]))
PY
  echo "calibration_monte_carlo: run $((i + 1))/$runs (seed $seed) done" >&2
done
python3 - "$csv" <<'PY'
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
for method in sorted({r["method"] for r in rows}):
    rs = [r for r in rows if r["method"] == method]
    n = len(rs)
    axes = ("heading", "pitch", "roll")
    rms = [math.sqrt(sum(float(r["err_%s_deg" % a]) ** 2 for r in rs) / n) for a in axes]
    worst = [max(abs(float(r["err_%s_deg" % a])) for r in rs) for a in axes]
    mean = [sum(float(r["err_%s_deg" % a]) for r in rs) / n for a in axes]
    within2 = [sum(abs(float(r["err_%s_deg" % a])) <= 2 * float(r["sigma_%s_deg" % a]) for r in rs) for a in axes]
    all3 = sum(all(abs(float(r["err_%s_deg" % a])) <= 0.003 for a in axes) for r in rs)
    print("%s: %d runs; mean error h/p/r %s deg; rms %s deg; largest %s deg; every angle within 0.003 deg in %d/%d runs; "
          "within 2 sigma h/p/r %s of %d (%.1f %% in all)" % (
              method, n, " / ".join("%.5f" % v for v in mean), " / ".join("%.5f" % v for v in rms),
              " / ".join("%.5f" % v for v in worst), all3, n, " / ".join(str(v) for v in within2), n,
              100.0 * sum(within2) / (3 * n)))
PY
