#!/usr/bin/env bash
# Availability and wrong cycles against the post-matched-filter SNR.
#   bash tools/validation/cycle_snr_sweep.sh [BUILD_DIR] [OUT_DIR] [SNR_DB...]
# Defaults: build, out/cycle_snr_sweep, SNRs 10 12 ... 30 dB; the SNR `asis` runs the scenario
# as it is (its own seed, noise and spreading: tools/validation/surface_reflection_run.sh).
# Environment:
#   SCENARIO   scenario to sweep (default scenarios/cycle_snr_sweep.yaml: spreading and absorption
#              off, so noise.snr_db is every reply's E/N0 per element)
#   PINGS      pings per SNR (default: the scenario's count)
#   THRESHOLD  cosine distance from the truth counted as a wrong cycle (default 0.05)
#   AIDS       processing.cycle_aid values to try (default "auto prior tracker off"); each is
#              run only if the build's configuration accepts the key (a build that refuses it
#              is measured single-ping only, as `default`)
#   EXTRA_PROCESSING  more processing keys for every run, as YAML mapping entries, e.g.
#              "min_snr_db: 10, detection_threshold_db: 10" (below min_snr_db, 15 dB by default,
#              a fix is low_snr whatever its cycles)
#   KEEP=1     keep the recordings (about 0.4 MB per second of recording)
#   REUSE=1    reprocess a recording kept (KEEP=1) in OUT by an earlier run of the same scenario
#              and PINGS instead of simulating it again
# Per SNR: `usbl simulate` (seed = scenario seed + SNR), then `usbl process` with --nav and
# without, once with the configuration as simulated (`default`) and once per accepted
# cycle_aid value; every fixes file is scored by cycle_score.py into OUT/sweep.csv, and
# cycle_sweep_plot.py draws OUT/cycle_snr_sweep.png.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="$(cd "${1:-$root/build}" && pwd)"
out="$(mkdir -p "${2:-$root/out/cycle_snr_sweep}" && cd "${2:-$root/out/cycle_snr_sweep}" && pwd)"
shift $(( $# > 2 ? 2 : $# ))
snrs=("$@")
[ ${#snrs[@]} -eq 0 ] && snrs=(10 12 14 16 18 20 22 24 26 28 30)
usbl="$build/apps/usbl"
[ -x "$usbl" ] || { echo "cycle_snr_sweep: no $usbl (build the usbl target)" >&2; exit 1; }
scenario="${SCENARIO:-$root/scenarios/cycle_snr_sweep.yaml}"
threshold="${THRESHOLD:-0.05}"
py=/usr/bin/python3
score="$root/tools/validation/cycle_score.py"
csv="$out/sweep.csv"
rm -f "$csv"
declare -A refused

with_cycle_aid() {  # system.yaml copy with processing.cycle_aid and EXTRA_PROCESSING set (same folder: relative paths hold)
  "$py" - "$1" "$2" "$3" "${EXTRA_PROCESSING:-}" <<'EOF'
import sys, yaml
src, value, dst, extra = sys.argv[1:]
with open(src, encoding="utf-8") as f:
    config = yaml.safe_load(f)
processing = config.setdefault("processing", {})
if extra:
    processing.update(yaml.safe_load("{" + extra + "}"))
if value != "default":
    processing["cycle_aid"] = value
with open(dst, "w", encoding="utf-8") as f:
    yaml.safe_dump(config, f, sort_keys=False)
EOF
}

for snr in "${snrs[@]}"; do
  sim="$out/snr_$snr"
  mkdir -p "$sim"
  s="$sim/scenario.yaml"
  "$py" - "$scenario" "$s" "$snr" "${PINGS:-}" <<'EOF'
import sys, yaml
src, dst, snr, pings = sys.argv[1:]
with open(src, encoding="utf-8") as f:
    scenario = yaml.safe_load(f)
if snr != "asis":
    scenario["seed"] = int(scenario["seed"]) + int(round(float(snr)))
    scenario["noise"]["snr_db"] = float(snr)
if pings:
    scenario["pings"]["count"] = int(pings)
with open(dst, "w", encoding="utf-8") as f:
    yaml.safe_dump(scenario, f, sort_keys=False)
EOF
  t0=$SECONDS
  if [ "${REUSE:-0}" = 1 ] && [ -s "$sim/simulated/recording.wav" ] && cmp -s "$s" "$sim/simulated.scenario.yaml"; then
    echo "snr $snr dB: reusing $sim/simulated"
  else
    nice -n 10 "$usbl" simulate --scenario "$s" --out "$sim/simulated" > "$sim/simulate.log" 2>&1
    cp "$s" "$sim/simulated.scenario.yaml"
    echo "snr $snr dB: simulated in $((SECONDS - t0)) s"
  fi
  for aid in default ${AIDS:-auto prior tracker off}; do
    [ -n "${refused[$aid]:-}" ] && continue
    config="$sim/simulated/system.yaml"
    if [ "$aid" != default ] || [ -n "${EXTRA_PROCESSING:-}" ]; then
      config="$sim/simulated/system_$aid.yaml"
      with_cycle_aid "$sim/simulated/system.yaml" "$aid" "$config"
    fi
    for nav in yes no; do
      [ -n "${refused[$aid,$nav]:-}" ] && continue
      fixes="$sim/fixes_${aid}_nav_$nav.csv"
      args=(process --config "$config" --wav "$sim/simulated/recording.wav" --out "$fixes")
      [ "$nav" = yes ] && args+=(--nav "$sim/simulated/nav.csv")
      t0=$SECONDS
      if ! nice -n 10 "$usbl" "${args[@]}" > "$sim/process_${aid}_nav_$nav.log" 2>&1; then
        log="$sim/process_${aid}_nav_$nav.log"
        if [ "$aid" != default ] && grep -q cycle_aid "$log"; then
          # An unknown key is refused whatever the navigation; any other complaint about the
          # key (a value that needs --nav, say) only for this navigation setting.
          if grep -q 'cycle_aid: unknown key' "$log"; then
            echo "  cycle_aid: $aid refused by this build ($(grep -m1 cycle_aid "$log"))"
            refused[$aid]=1
            break
          fi
          echo "  cycle_aid: $aid refused with nav=$nav ($(grep -m1 cycle_aid "$log"))"
          refused[$aid,$nav]=1
          continue
        fi
        echo "cycle_snr_sweep: usbl process failed, see $sim/process_${aid}_nav_$nav.log" >&2
        exit 1
      fi
      "$py" "$score" --truth "$sim/simulated/truth.csv" --fixes "$fixes" --config "$config" \
        --threshold "$threshold" --tag snr_set_db="$snr" --tag nav="$nav" --tag cycle_aid="$aid" \
        --label "snr $snr nav $nav $aid" --csv "$csv" --append --errors "$sim/errors_${aid}_nav_$nav.csv" \
        | sed "s/^/  ($((SECONDS - t0)) s) /"
    done
  done
  [ "${KEEP:-0}" = 1 ] || rm -f "$sim/simulated/recording.wav"
done
if [[ " ${snrs[*]} " == *" asis "* ]]; then
  echo "wrote $csv"
else
  "$py" "$root/tools/validation/cycle_sweep_plot.py" "$csv" "$out/cycle_snr_sweep.png"
  echo "wrote $csv and $out/cycle_snr_sweep.png"
fi
