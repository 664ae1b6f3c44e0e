#!/usr/bin/env bash
# Any mounting, end to end: scenarios/mounting_racetrack.yaml with the array mounted
# standard (looking down), upside down (looking up) and sideways (looking to starboard), each
# simulated, processed and calibrated with --method all; prints a markdown table of every
# method's angle errors (against the true 2 deg misalignment) and 1-sigma, in millidegrees.
#   bash tools/validation/mounting_sweep.sh [BUILD_DIR] [OUT_DIR] [MOUNTINGS...]
# Defaults: build, out/mounting_sweep, standard upside_down sideways_starboard.
# About a minute per mounting on 2 shared cores.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$root/build}"
out="${2:-$root/out/mounting_sweep}"
shift $(( $# > 2 ? 2 : $# ))
mountings=("$@")
[ ${#mountings[@]} -eq 0 ] && mountings=(standard upside_down sideways_starboard)
usbl="$build/apps/usbl"
[ -x "$usbl" ] || { echo "mounting_sweep: $usbl not found (build first)" >&2; exit 1; }
scenario="${USBL_SWEEP_SCENARIO:-$root/scenarios/mounting_racetrack.yaml}"
mkdir -p "$out"

rows() {  # report.json of usbl calibrate --method all -> one markdown row per method
  /usr/bin/python3 - "$1" "$2" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
for r in d["side_by_side"]:
    if "heading_deg" not in r:
        print("| %s | %s | %s | | | |" % (sys.argv[2], r["method"], r["status"]))
        continue
    e = [1000 * (r[k] - 2.0) for k in ("heading_deg", "pitch_deg", "roll_deg")]
    s = [1000 * (r["sigma_" + k] or float("nan")) for k in ("heading_deg", "pitch_deg", "roll_deg")]
    print("| %s | %s | %s | %s | %d | %.4f |" % (sys.argv[2], r["method"], " / ".join("%+.2f" % v for v in e),
          " / ".join("%.2f" % v for v in s), r["fixes_used"], r["horizontal_error_after_rms_m"]))
PY
}

echo "| mounting | method | error h / p / r (mdeg) | 1-sigma h / p / r (mdeg) | fixes used | horizontal rms after (m) |"
echo "|---|---|---|---|---|---|"
for m in "${mountings[@]}"; do
  dir="$out/$m"
  mkdir -p "$dir"
  sed "s/^  mounting: .*/  mounting: $m/" "$scenario" > "$dir/scenario.yaml"
  "$usbl" simulate --scenario "$dir/scenario.yaml" --out "$dir/sim" >"$dir/simulate.log" 2>&1
  "$usbl" process --config "$dir/sim/system.yaml" --wav "$dir/sim/recording.wav" --nav "$dir/sim/nav.csv" \
    --out "$dir/fixes.csv" >"$dir/process.log" 2>&1
  "$usbl" calibrate --config "$dir/sim/system.yaml" --fixes "$dir/fixes.csv" --nav "$dir/sim/nav.csv" \
    --method all --direction-noise snr --range-sigma 0.002 --truth "$dir/sim/truth.json" \
    --report "$dir/calibration.json" >"$dir/calibrate.log" 2>&1
  rm -f "$dir/sim/recording.wav"
  rows "$dir/calibration.json" "$m"
done
