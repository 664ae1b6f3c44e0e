#!/usr/bin/env bash
# Any mounting, end to end, over seeds: the Section V system on a double racetrack
# (scenarios/mounting_racetrack.yaml, transponders to starboard; mounting_racetrack_port.yaml,
# its mirror with the transponders to port) with the array mounted standard (looking down),
# upside down (looking up) and sideways (looking to the transponders' side); each seed is
# simulated, processed and calibrated with --method all. Prints, per mounting and method,
# the rms, mean and largest error of each angle against the true 2 deg, the mean reported 1-sigma,
# the rms of error / sigma, the 2-sigma coverage and the rms ratio to the standard mounting on
# the same track (with a paired bootstrap over the seeds); per-run rows go to OUT_DIR/runs.csv.
#   nice -n 10 bash tools/validation/mounting_sweep.sh [BUILD_DIR] [OUT_DIR] [SEEDS] [FIRST_SEED] [CASES...]
# A case is MOUNTING@TRACK with TRACK starboard or port. Defaults: build, out/mounting_sweep,
# 10 seeds from 1, standard@starboard upside_down@starboard sideways_starboard@starboard
# standard@port sideways_port@port. USBL_SWEEP_JOBS=2 runs two seeds at once;
# USBL_SWEEP_REUSE=1 keeps the fixes of an earlier sweep in OUT_DIR and only calibrates again;
# USBL_SWEEP_PASSES=2 processes twice, the second time with the first pass's lsq angles.
# 10 s (quiet) to 1.5 min (load 25) per seed, case and process pass on 2 shared cores.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$root/build}"
out="${2:-$root/out/mounting_sweep}"
seeds="${3:-10}"
first="${4:-1}"
shift $(( $# > 4 ? 4 : $# ))
cases=("$@")
[ ${#cases[@]} -eq 0 ] &&
  cases=(standard@starboard upside_down@starboard sideways_starboard@starboard standard@port sideways_port@port)
usbl="$build/apps/usbl"
[ -x "$usbl" ] || { echo "mounting_sweep: $usbl not found (build first)" >&2; exit 1; }
mkdir -p "$out"
export usbl root out

run_one() {  # CASE SEED: simulate, process and calibrate one seed of one case
  local mounting="${1%@*}" track="${1#*@}" seed="$2"
  local scenario="$root/scenarios/mounting_racetrack.yaml"
  [ "$track" = port ] && scenario="$root/scenarios/mounting_racetrack_port.yaml"
  local dir="$out/$1/seed$seed" cfg
  mkdir -p "$dir"
  if [ "${USBL_SWEEP_REUSE:-0}" != 1 ] || [ ! -s "$dir/fixes.csv" ]; then
    sed -e "s/^  mounting: .*/  mounting: $mounting/" -e "s/^seed: .*/seed: $seed/" "$scenario" > "$dir/scenario.yaml"
    "$usbl" simulate --scenario "$dir/scenario.yaml" --out "$dir/sim" > "$dir/simulate.log" 2>&1
    cfg="$dir/sim/system.yaml"
    if [ "${USBL_SWEEP_PASSES:-1}" = 2 ]; then
      # First pass for the angles only: the front end's moving-array correction turns the
      # array's travel with the configured installation, so the second pass processes with them.
      "$usbl" process --config "$cfg" --wav "$dir/sim/recording.wav" --nav "$dir/sim/nav.csv" \
        --out "$dir/fixes_pass1.csv" > "$dir/process_pass1.log" 2>&1
      "$usbl" calibrate --config "$cfg" --fixes "$dir/fixes_pass1.csv" --nav "$dir/sim/nav.csv" \
        --method lsq --direction-noise snr --range-sigma 0.002 --report "$dir/calibration_pass1.json" \
        --write-config "$dir/system_pass1.yaml" > "$dir/calibrate_pass1.log" 2>&1
      cfg="$dir/system_pass1.yaml"
    fi
    "$usbl" process --config "$cfg" --wav "$dir/sim/recording.wav" --nav "$dir/sim/nav.csv" \
      --out "$dir/fixes.csv" > "$dir/process.log" 2>&1
    echo "$cfg" > "$dir/config_used"
    rm -f "$dir/sim/recording.wav"
  fi
  cfg="$(cat "$dir/config_used" 2>/dev/null || echo "$dir/sim/system.yaml")"
  "$usbl" calibrate --config "$cfg" --fixes "$dir/fixes.csv" --nav "$dir/sim/nav.csv" \
    --method all --direction-noise snr --range-sigma 0.002 --truth "$dir/sim/truth.json" \
    --report "$dir/calibration.json" > "$dir/calibrate.log" 2>&1
  echo "mounting_sweep: $1 seed $seed done" >&2
}
export -f run_one

for c in "${cases[@]}"; do
  case "${c#*@}" in starboard | port) ;; *) echo "mounting_sweep: case '$c': track must be starboard or port" >&2; exit 2 ;; esac
done
# Seed by seed, so that the first seeds of every case are done first.
for ((i = 0; i < seeds; ++i)); do
  for c in "${cases[@]}"; do echo "$c $((first + i))"; done
done | xargs -P "${USBL_SWEEP_JOBS:-1}" -L 1 bash -c 'run_one "$0" "$1"'

/usr/bin/python3 - "$out" "$seeds" "$first" "${cases[@]}" <<'PY'
import json, math, os, sys
import numpy as np
out, seeds, first, cases = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4:]
axes = ("heading_deg", "pitch_deg", "roll_deg")
# err[case][method] -> (seed list, errors n x 3 in mdeg, sigmas n x 3 in mdeg, fixes used)
data, rows = {}, []
for c in cases:
    for s in range(first, first + seeds):
        d = json.load(open(os.path.join(out, c, "seed%d" % s, "calibration.json")))
        for r in d["side_by_side"]:
            if "heading_deg" not in r:
                rows.append((c, s, r["method"], r["status"]))
                continue
            e = [1000.0 * (r[k] - 2.0) for k in axes]
            sg = [1000.0 * r["sigma_" + k] for k in axes]
            rows.append((c, s, r["method"], "ok", e, sg, r["fixes_used"]))
            data.setdefault(c, {}).setdefault(r["method"], {})[s] = (e, sg, r["fixes_used"])
with open(os.path.join(out, "runs.csv"), "w") as f:
    f.write("case,seed,method,status,err_h_mdeg,err_p_mdeg,err_r_mdeg,sigma_h_mdeg,sigma_p_mdeg,sigma_r_mdeg,fixes_used\n")
    for r in rows:
        f.write(",".join(str(v) for v in r[:4]) + ("," + ",".join("%.4f" % v for v in r[4] + r[5]) + ",%d" % r[6]
                                                   if len(r) > 4 else ",,,,,,,") + "\n")

def arrays(c, m):
    runs = data.get(c, {}).get(m, {})
    ss = sorted(runs)
    return ss, np.array([runs[s][0] for s in ss]), np.array([runs[s][1] for s in ss]), [runs[s][2] for s in ss]

rng = np.random.default_rng(1)
def ratio(c, m):
    """rms ratio to standard on the same track, per axis, with a paired bootstrap 68 % interval."""
    base = "standard@" + c.split("@")[1]
    if c == base or base not in data:
        return None
    s1, e1, _, _ = arrays(c, m)
    s0, e0, _, _ = arrays(base, m)
    common = sorted(set(s1) & set(s0))
    if len(common) < 3:
        return None
    a = np.array([e1[s1.index(s)] for s in common])
    b = np.array([e0[s0.index(s)] for s in common])
    r = np.sqrt((a ** 2).mean(0) / (b ** 2).mean(0))
    idx = rng.integers(0, len(common), size=(4000, len(common)))
    boot = np.sqrt((a[idx] ** 2).mean(1) / (b[idx] ** 2).mean(1))
    lo, hi = np.percentile(boot, [16, 84], axis=0)
    return " / ".join("%.2f [%.2f, %.2f]" % v for v in zip(r, lo, hi))

print("| case (mounting @ transponders' side) | method | runs | rms error h / p / r (mdeg) | mean error h / p / r (mdeg) | largest h / p / r (mdeg) | mean 1-sigma h / p / r (mdeg) | error / sigma rms h / p / r | within 2 sigma | rms / standard's, same track, h / p / r [68 % bootstrap] |")
print("|---|---|---|---|---|---|---|---|---|---|")
for c in cases:
    for m in ("paper", "wahba", "lsq"):
        ss, e, sg, used = arrays(c, m)
        failed = sum(1 for r in rows if r[0] == c and r[2] == m and r[3] != "ok")
        if not ss:
            print("| %s | %s | 0 (%d failed) | | | | | | | |" % (c, m, failed))
            continue
        n = len(ss)
        rms = np.sqrt((e ** 2).mean(0))
        big = np.abs(e).max(0)
        z = e / sg
        zr = np.sqrt((z ** 2).mean(0))
        within = (np.abs(z) <= 2.0).sum()
        rt = ratio(c, m)
        print("| %s | %s | %d%s | %s | %s | %s | %s | %s | %d / %d = %.0f %% | %s |" % (
            c, m, n, " (%d failed)" % failed if failed else "", " / ".join("%.2f" % v for v in rms),
            " / ".join("%+.2f" % v for v in e.mean(0)), " / ".join("%.2f" % v for v in big), " / ".join("%.2f" % v for v in sg.mean(0)),
            " / ".join("%.2f" % v for v in zr), within, 3 * n, 100.0 * within / (3 * n), rt or "-"))
PY
