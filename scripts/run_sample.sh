#!/usr/bin/env bash
# README command 1: install what is missing, build, and run the main job on the bundled sample.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
usbl_install_packages
usbl_build

out="$USBL_ROOT/out/sample"
mkdir -p "$out"
usbl="$USBL_BUILD_DIR/apps/usbl"
# The paper's case (L = 1000 m, h = 100 m): Tables 1-3 and Fig. 13-18.
"$usbl" influence --horizontal-distance 1000 --depth 100 --angles 0.1,0.14,0.15,0.2,0.5,1,1.4,2,5 \
  --out "$out/influence.txt"
"$usbl" influence --horizontal-distance 1000 --depth 100 --angles 0.1,0.14,0.15,0.2,0.5,1,1.4,2,5 \
  --format csv --out "$out/influence.csv"
"$usbl" influence --depth 100 --angles 0.5,1,2 --plot "$out/plots" --format csv --out "$out/plotted_angles.csv" 2>/dev/null
cat "$out/influence.txt"
echo
echo "Output written to $out: influence.txt, influence.csv and plots/fig13..fig18 (PNG)"
