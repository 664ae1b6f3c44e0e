#!/usr/bin/env bash
# A transponder that does not answer: false detections and false fixes in its windows
# (docs/front-end.md, "Detection, noise floor, SNR").
#   bash tools/validation/silent_transponder.sh [BUILD_DIR] [OUT_DIR] [SNR_DB...]
# Defaults: build, out/silent_transponder, SNRs 13 30. Per SNR the scenario (SCENARIO, default
# scenarios/cycle_snr_sweep.yaml, its noise.snr_db set to SNR) is simulated twice with the
# same seed: as it is, for the configuration (system.yaml: every transponder, surveyed), and
# without the transponder SILENT (default T1), for the recording. The recording is processed
# with the full configuration and --nav, per processing.cycle_aid in AIDS (default "auto off"),
# so every window of SILENT holds only noise, the other transponders' replies and their
# multipath: each of its fixes that is not no_detection is a false detection, each ok fix a
# false fix. The other transponders are scored against truth as in cycle_snr_sweep.sh.
# Environment: PINGS (pings per SNR), SILENT, AIDS, EXTRA_PROCESSING (YAML mapping entries
# for every run, e.g. "detection_threshold_db: 13"). Writes OUT/silent.csv.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="$(cd "${1:-$root/build}" && pwd)"
out="$(mkdir -p "${2:-$root/out/silent_transponder}" && cd "${2:-$root/out/silent_transponder}" && pwd)"
shift $(( $# > 2 ? 2 : $# ))
snrs=("$@")
[ ${#snrs[@]} -eq 0 ] && snrs=(13 30)
usbl="$build/apps/usbl"
[ -x "$usbl" ] || { echo "silent_transponder: no $usbl (build the usbl target)" >&2; exit 1; }
scenario="${SCENARIO:-$root/scenarios/cycle_snr_sweep.yaml}"
silent="${SILENT:-T1}"
py=/usr/bin/python3
csv="$out/silent.csv"
echo "snr_db,cycle_aid,silent,windows,no_detection,low_snr,ambiguous,ok,other,largest_snr_db" > "$csv"
for snr in "${snrs[@]}"; do
  d="$out/snr_$snr"
  mkdir -p "$d"
  "$py" - "$scenario" "$d" "$snr" "${PINGS:-}" "$silent" <<'EOF'
import sys, yaml
src, d, snr, pings, silent = sys.argv[1:]
with open(src, encoding="utf-8") as f:
    scenario = yaml.safe_load(f)
scenario["seed"] = int(scenario["seed"]) + int(round(float(snr)))
scenario["noise"]["snr_db"] = float(snr)
if pings:
    scenario["pings"]["count"] = int(pings)
with open(f"{d}/full.yaml", "w", encoding="utf-8") as f:
    yaml.safe_dump(scenario, f, sort_keys=False)
kept = [t for t in scenario["transponders"] if t["id"] != silent]
if len(kept) == len(scenario["transponders"]):
    raise SystemExit(f"silent_transponder: no transponder {silent!r} in {src}")
scenario["transponders"] = kept
with open(f"{d}/silent.yaml", "w", encoding="utf-8") as f:
    yaml.safe_dump(scenario, f, sort_keys=False)
EOF
  nice -n 10 "$usbl" simulate --scenario "$d/full.yaml" --out "$d/full" > "$d/simulate_full.log" 2>&1
  nice -n 10 "$usbl" simulate --scenario "$d/silent.yaml" --out "$d/silent" > "$d/simulate_silent.log" 2>&1
  rm -f "$d/full/recording.wav"
  for aid in ${AIDS:-auto off}; do
    config="$d/full/system_$aid.yaml"
    "$py" - "$d/full/system.yaml" "$aid" "$config" "${EXTRA_PROCESSING:-}" <<'EOF'
import sys, yaml
src, value, dst, extra = sys.argv[1:]
with open(src, encoding="utf-8") as f:
    config = yaml.safe_load(f)
processing = config.setdefault("processing", {})
if extra:
    processing.update(yaml.safe_load("{" + extra + "}"))
processing["cycle_aid"] = value
with open(dst, "w", encoding="utf-8") as f:
    yaml.safe_dump(config, f, sort_keys=False)
EOF
    fixes="$d/fixes_$aid.csv"
    nice -n 10 "$usbl" process --config "$config" --wav "$d/silent/recording.wav" --nav "$d/silent/nav.csv" \
      --out "$fixes" > "$d/process_$aid.log" 2>&1
    "$py" - "$fixes" "$silent" "$snr" "$aid" "$csv" <<'EOF'
import csv, sys
fixes, silent, snr, aid, out = sys.argv[1:]
counts = {"no_detection": 0, "low_snr": 0, "ambiguous": 0, "ok": 0, "other": 0}
largest = float("-inf")
n = 0
with open(fixes, newline="", encoding="utf-8") as f:
    for row in csv.DictReader(f):
        if row["transponder"] != silent or row["status"] == "outside_recording":
            continue
        n += 1
        status = row["status"]
        counts[status if status in counts else "other"] += 1
        if row.get("snr_db"):
            largest = max(largest, float(row["snr_db"]))
print(f"  snr {snr} dB, {aid}: {silent} silent in {n} windows: " +
      ", ".join(f"{k} {v}" for k, v in counts.items()) + f"; largest SNR estimate {largest:.2f} dB")
with open(out, "a", encoding="utf-8") as f:
    f.write(f"{snr},{aid},{silent},{n}," + ",".join(str(counts[k]) for k in counts) + f",{largest:.2f}\n")
EOF
    "$py" "$root/tools/validation/cycle_score.py" --truth "$d/silent/truth.csv" --fixes "$fixes" --config "$config" \
      --label "snr $snr $aid, others" | sed 's/^/  /'
  done
  [ "${KEEP:-0}" = 1 ] || rm -f "$d/silent/recording.wav"
done
echo "wrote $csv"
