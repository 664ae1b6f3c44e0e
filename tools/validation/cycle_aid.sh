#!/usr/bin/env bash
# Prior-aided cycles and the tracker at low SNR (docs/front-end.md): one simulated recording
# of scenarios/low_snr_cycles.yaml (or USBL_SCENARIO), processed three ways -- single ping
# (cycle_aid off), with navigation and the surveyed transponder (auto -> prior), and without
# navigation (cycle_aid tracker: the track in U) -- each summarised against truth.csv.
#   bash tools/validation/cycle_aid.sh [BUILD_DIR] [OUT_DIR] [SNR_DB]
# Defaults: build, out/cycle_aid, the scenario's snr_db. About 1-2 min on 2 shared cores.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$root/build}"
out="${2:-$root/out/cycle_aid}"
snr="${3:-}"
usbl="$build/apps/usbl"
[ -x "$usbl" ] || { echo "cycle_aid: $usbl not found (build first)" >&2; exit 1; }
scenario="${USBL_SCENARIO:-$root/scenarios/low_snr_cycles.yaml}"
mkdir -p "$out"
if [ -n "$snr" ]; then
  sed "s/^  snr_db: .*/  snr_db: $snr/" "$scenario" > "$out/scenario.yaml"
else
  cp "$scenario" "$out/scenario.yaml"
fi
"$usbl" simulate --scenario "$out/scenario.yaml" --out "$out/sim" > "$out/simulate.log" 2>&1
sim="$out/sim"
# The same configuration with only processing.cycle_aid changed.
for aid in off auto tracker; do
  python3 - "$sim/system.yaml" "$out/system_$aid.yaml" "$aid" <<'PY'
import sys, yaml
config = yaml.safe_load(open(sys.argv[1]))
config.setdefault("processing", {})["cycle_aid"] = sys.argv[3]
yaml.safe_dump(config, open(sys.argv[2], "w"), sort_keys=False)
PY
  # Relative paths of system.yaml (pings.csv) stay valid beside it.
  mv "$out/system_$aid.yaml" "$sim/system_$aid.yaml"
done
"$usbl" process --config "$sim/system_off.yaml" --wav "$sim/recording.wav" --nav "$sim/nav.csv" --out "$out/fixes_off.csv" > "$out/off.log" 2>&1
"$usbl" process --config "$sim/system_auto.yaml" --wav "$sim/recording.wav" --nav "$sim/nav.csv" --out "$out/fixes_nav.csv" > "$out/nav.log" 2>&1
"$usbl" process --config "$sim/system_tracker.yaml" --wav "$sim/recording.wav" --out "$out/fixes_tracker.csv" > "$out/tracker.log" 2>&1
summary="$root/tools/validation/cycle_aid_summary.py"
python3 "$summary" "$sim/truth.csv" "$out/fixes_off.csv" local "single ping (off)"
python3 "$summary" "$sim/truth.csv" "$out/fixes_nav.csv" local "navigation + survey (auto)"
python3 "$summary" "$sim/truth.csv" "$out/fixes_tracker.csv" array "no navigation (tracker)"
