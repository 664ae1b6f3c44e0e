#!/usr/bin/env bash
# Ok and wrong-cycle fractions with the surface-reflected path at long range: simulates and
# scores scenarios/surface_reflection_200m.yaml (200 m slant, transponders 95/100 m deep),
# scenarios/surface_reflection_200m_shallow.yaml (200 m slant, 10/15 m deep) and
# scenarios/surface_reflection_lines.yaml (96-200 m, 20/25 m deep) through cycle_snr_sweep.sh
# as they are (their own seed and SNR), with --nav and without and per accepted
# processing.cycle_aid.
#   bash tools/validation/surface_reflection_run.sh [BUILD_DIR] [OUT_DIR] [SCENARIO...]
# Defaults: build, out/surface_reflection, the three scenarios; PINGS, THRESHOLD, AIDS, KEEP, REUSE as in
# cycle_snr_sweep.sh. Writes OUT/<scenario>/sweep.csv and OUT/summary.csv (all of them).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$root/build}"
out="$(mkdir -p "${2:-$root/out/surface_reflection}" && cd "${2:-$root/out/surface_reflection}" && pwd)"
shift $(( $# > 2 ? 2 : $# ))
scenarios=("$@")
[ ${#scenarios[@]} -eq 0 ] && scenarios=("$root/scenarios/surface_reflection_200m.yaml" "$root/scenarios/surface_reflection_200m_shallow.yaml" "$root/scenarios/surface_reflection_lines.yaml")
summary="$out/summary.csv"
rm -f "$summary"
for sc in "${scenarios[@]}"; do
  name="$(basename "${sc%.yaml}")"
  echo "### $name"
  SCENARIO="$sc" bash "$root/tools/validation/cycle_snr_sweep.sh" "$build" "$out/$name" asis
  if [ -s "$summary" ]; then
    tail -n +2 "$out/$name/sweep.csv" | sed "s|^|$name,|" >> "$summary"
  else
    { head -1 "$out/$name/sweep.csv" | sed 's|^|scenario,|'; tail -n +2 "$out/$name/sweep.csv" | sed "s|^|$name,|"; } > "$summary"
  fi
done
echo "wrote $summary"
