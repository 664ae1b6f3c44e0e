#!/usr/bin/env bash
# The bias of the installation angles through simulator, front end and least squares, from
# antithetic pairs (docs/front-end.md "A small bias at low elevation"): each seed is simulated
# twice, as it is and with `antithetic: true` (every error draw negated: acoustic noise,
# navigation, the references' GNSS; geometry and motion phases kept), processed with the true
# installation (so the first pass's zero angles do not enter) and calibrated. The mean of a
# pair holds no first-order error, only the bias (what does not change sign with the noise:
# the noise-free error and any even-order effect of the noise), so a few seeds measure it to
# a few hundredths of a millidegree, where a Monte Carlo of 50 single runs has a standard error
# of 0.2 mdeg. Half the difference of a pair is the first-order error of that seed.
#   nice -n 10 bash tools/validation/antithetic_bias.sh [BUILD_DIR] [OUT_DIR] [SCENARIO] [SEEDS] [FIRST_SEED]
# Defaults: build, out/antithetic_bias, scenarios/moving_reference.yaml, 4 seeds from 1.
# USBL_ANTITHETIC_CALIBRATE_OPTIONS: extra `usbl calibrate` options (default none: its
# defaults, as tools/validation/moving_reference_monte_carlo.sh). USBL_ANTITHETIC_NOISE_FREE=1
# also simulates the seed without any noise or navigation error (float32 recording) and
# calibrates those fixes with the run's weights (its snr_db per fix, its estimated noise of
# each group held, no rejection): the noise-free error under the weights the noise sets, which
# is what the bias is when the noise adds nothing even-order. About 40 s per seed (60 s with
# the noise-free run) on 2 shared cores.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$root/build}"
out="${2:-$root/out/antithetic_bias}"
scenario="${3:-$root/scenarios/moving_reference.yaml}"
seeds="${4:-4}"
first="${5:-1}"
usbl="$build/apps/usbl"
[ -x "$usbl" ] || { echo "antithetic_bias: $usbl not found (build first)" >&2; exit 1; }
mkdir -p "$out"
simulate_and_process() {  # DIR: simulate DIR/scenario.yaml, process it with the true installation
  local dir="$1"
  "$usbl" simulate --scenario "$dir/scenario.yaml" --out "$dir/sim" > "$dir/simulate.log" 2>&1
  # The true installation in place of the simulator's zero angles (beside system.yaml: a
  # moving reference's track file is named relative to it).
  python3 - "$dir/sim/system.yaml" "$dir/sim/truth.json" "$dir/sim/system_true.yaml" <<'PY'
import json, re, sys
text = open(sys.argv[1]).read()
inst = json.load(open(sys.argv[2]))["installation"]
for key in ("heading_deg", "pitch_deg", "roll_deg"):
    text = re.sub(r"(\n  %s: )[-0-9.e]+" % key, r"\g<1>%r" % inst[key], text, count=1)
open(sys.argv[3], "w").write(text)
PY
  "$usbl" process --config "$dir/sim/system_true.yaml" --wav "$dir/sim/recording.wav" --nav "$dir/sim/nav.csv" \
    --out "$dir/fixes.csv" > "$dir/process.log" 2>&1
  rm -f "$dir/sim/recording.wav"
}

for ((i = 0; i < seeds; ++i)); do
  seed=$((first + i))
  for twin in run twin; do
    dir="$out/seed$seed/$twin"
    mkdir -p "$dir"
    { [ "$twin" = twin ] && echo "antithetic: true"; sed -e "s/^seed: .*/seed: $seed/" "$scenario"; } > "$dir/scenario.yaml"
    simulate_and_process "$dir"
    # shellcheck disable=SC2086
    "$usbl" calibrate --config "$dir/sim/system_true.yaml" --fixes "$dir/fixes.csv" --nav "$dir/sim/nav.csv" \
      --method lsq ${USBL_ANTITHETIC_CALIBRATE_OPTIONS:-} --truth "$dir/sim/truth.json" --report "$dir/calibration.json" \
      > "$dir/calibrate.log" 2>&1
  done
  if [ "${USBL_ANTITHETIC_NOISE_FREE:-0}" = 1 ]; then
    dir="$out/seed$seed/noise_free"
    mkdir -p "$dir"
    sed -e "s/^seed: .*/seed: $seed/" \
        -e 's/^  rms_fs: .*/  rms_fs: 0.0\n  amplitude_at_1m_fs: 0.5/' -e '/^  snr_db:/d' -e '/^  reference_range_m:/d' \
        -e 's/sample_format: pcm16/sample_format: float32/' \
        -e 's/horizontal_m: [0-9.]*, horizontal_ppm: [0-9.]*, vertical_m: [0-9.]*, vertical_ppm: [0-9.]*/horizontal_m: 0.0, horizontal_ppm: 0.0, vertical_m: 0.0, vertical_ppm: 0.0/' \
        -e 's/gnss_sigma_m: .*/gnss_sigma_m: 0.0/' "$scenario" > "$dir/scenario.yaml"
    simulate_and_process "$dir"
    # The run's weights: its snr_db per fix, its moving references' track sigmas and its
    # estimated noise of each group.
    options="$(python3 - "$out/seed$seed/run" "$dir/fixes.csv" "$dir/fixes_run_snr.csv" <<'PY'
import csv, json, os, sys
run, fixes, out = sys.argv[1:]
free_sim, run_sim = os.path.join(os.path.dirname(fixes), "sim"), os.path.join(run, "sim")
for name in os.listdir(free_sim):
    if not name.endswith("_track.csv"):
        continue
    run_rows = list(csv.DictReader(open(os.path.join(run_sim, name))))
    rows = list(csv.DictReader(open(os.path.join(free_sim, name))))
    sigmas = [c for c in rows[0] if "sigma" in c] if rows else []
    for r, q in zip(rows, run_rows):
        for c in sigmas:
            r[c] = q[c]
    with open(os.path.join(free_sim, name), "w") as f:
        w = csv.DictWriter(f, list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
snr = {(r["ping"], r["transponder"]): r["snr_db"] for r in csv.DictReader(open(os.path.join(run, "fixes.csv")))}
rows = csv.DictReader(open(fixes))
w = csv.DictWriter(open(out, "w"), rows.fieldnames)
w.writeheader()
for r in rows:
    r["snr_db"] = snr.get((r["ping"], r["transponder"]), r["snr_db"])
    w.writerow(r)
groups = {g["group"]: g for g in json.load(open(os.path.join(run, "calibration.json")))["methods"]["lsq"]["noise_groups"]}
sigma = lambda name: groups[name].get("estimated_sigma", groups[name]["prior_sigma"])
print("--no-estimate-noise --reject 1e9 --range-sigma %.6g --rtk-horizontal-sigma %.6g --rtk-vertical-sigma %.6g" % (
    sigma("range"), sigma("navigation_horizontal"), sigma("navigation_vertical")))
PY
)"
    # shellcheck disable=SC2086
    "$usbl" calibrate --config "$dir/sim/system_true.yaml" --fixes "$dir/fixes_run_snr.csv" --nav "$dir/sim/nav.csv" \
      --method lsq ${USBL_ANTITHETIC_CALIBRATE_OPTIONS:-} $options --truth "$dir/sim/truth.json" \
      --report "$dir/calibration.json" > "$dir/calibrate.log" 2>&1
  fi
  echo "antithetic_bias: seed $seed done" >&2
done
python3 - "$out" "$seeds" "$first" <<'PY'
import json, math, os, sys
out, seeds, first = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
axes = ("heading_deg", "pitch_deg", "roll_deg")
def errors(d):
    r = json.load(open(os.path.join(d, "calibration.json")))
    t = json.load(open(os.path.join(d, "sim", "truth.json")))["installation"]
    return [1000.0 * (r[a] - t[a]) for a in axes], [1000.0 * r["sigma_" + a] for a in axes]
even, odd, sigma, noise_free = [], [], [], []
print("seed  bias (mean of the pair) h / p / r (mdeg)  first-order error (half the difference)  1-sigma")
for s in range(first, first + seeds):
    (a, sa), (b, _) = errors(os.path.join(out, "seed%d" % s, "run")), errors(os.path.join(out, "seed%d" % s, "twin"))
    even.append([(x + y) / 2 for x, y in zip(a, b)])
    odd.append([(x - y) / 2 for x, y in zip(a, b)])
    sigma.append(sa)
    line = "%4d  %+.3f / %+.3f / %+.3f                    %+.3f / %+.3f / %+.3f                   %.3f / %.3f / %.3f" % (
        s, *even[-1], *odd[-1], *sa)
    free = os.path.join(out, "seed%d" % s, "noise_free")
    if os.path.exists(os.path.join(free, "calibration.json")):
        noise_free.append(errors(free)[0])
        line += "   noise-free, same weights %+.3f / %+.3f / %+.3f" % tuple(noise_free[-1])
    print(line)
n = len(even)
mean = [sum(e[k] for e in even) / n for k in range(3)]
se = [math.sqrt(sum((e[k] - mean[k]) ** 2 for e in even) / (n - 1) / n) if n > 1 else float("nan") for k in range(3)]
rms_odd = [math.sqrt(sum(o[k] ** 2 for o in odd) / n) for k in range(3)]
mean_sigma = [sum(x[k] for x in sigma) / n for k in range(3)]
print("bias h / p / r: %s mdeg over %d pairs" % (" / ".join("%+.3f +- %.3f" % v for v in zip(mean, se)), n))
if noise_free:
    m = len(noise_free)
    print("noise-free error with the run's weights h / p / r: %s mdeg over %d seeds" % (
        " / ".join("%+.3f" % (sum(e[k] for e in noise_free) / m) for k in range(3)), m))
print("bias / mean 1-sigma: %s; first-order error rms / mean 1-sigma: %s" % (
    " / ".join("%+.2f" % (m / s) for m, s in zip(mean, mean_sigma)),
    " / ".join("%.2f" % (r / s) for r, s in zip(rms_odd, mean_sigma))))
PY
