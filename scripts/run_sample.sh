#!/usr/bin/env bash
# README command 1: install what is missing, build, and run the main job on the bundled
# sample: `usbl process` turns samples/sample/recording.wav (4 channels, 2 transponders,
# made by `usbl simulate` from samples/sample_scenario.yaml) into fixes, which are then
# compared with the simulator's truth.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
usbl_install_packages
usbl_build

sample="$USBL_ROOT/samples/sample"
out="$USBL_ROOT/out/sample"
mkdir -p "$out"
usbl="$USBL_BUILD_DIR/apps/usbl"
"$usbl" process --config "$sample/system.yaml" --wav "$sample/recording.wav" --nav "$sample/nav.csv" \
  --out "$out/fixes.csv"
# The paper's influence tables (L = 1000 m, h = 100 m) beside it.
"$usbl" influence --horizontal-distance 1000 --depth 100 --format csv --out "$out/influence.csv" 2>/dev/null

# Summary against the truth, with the standard tools only.
awk -F, -v truth="$sample/truth.csv" '
  BEGIN {
    while ((getline line < truth) > 0) {
      n = split(line, f, ",")
      if (f[1] == "ping") { for (k = 1; k <= n; ++k) col[f[k]] = k; continue }
      key = f[col["ping"]] "," f[col["transponder"]]
      true_range[key] = f[col["slant_range_m"]]
      true_cx[key] = f[col["cos_x"]]; true_cy[key] = f[col["cos_y"]]
    }
  }
  NR == 1 { for (k = 1; k <= NF; ++k) fcol[$k] = k; next }
  {
    rows++; status[$fcol["status"]]++
    if ($fcol["status"] != "ok") next
    key = $fcol["ping"] "," $fcol["transponder"]
    dr = $fcol["slant_range_m"] - true_range[key]; sr += dr * dr
    dx = $fcol["cos_x"] - true_cx[key]; dy = $fcol["cos_y"] - true_cy[key]; sd += dx * dx + dy * dy
    ok++
  }
  END {
    printf "fixes: %d rows", rows; for (s in status) printf ", %s %d", s, status[s]; printf "\n"
    if (ok) printf "against the truth: slant range RMS %.3f m, direction-cosine RMS %.2e\n", sqrt(sr / ok), sqrt(sd / ok)
  }' "$out/fixes.csv"
echo "Output written to $out/fixes.csv (and influence.csv)"
