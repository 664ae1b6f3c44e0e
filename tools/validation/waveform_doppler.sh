#!/usr/bin/env bash
# Timing bias, its residual after the front end's coupling correction and the peak loss of
# LFM, HFM and BPSK replies against radial speed -3..3 m/s (tools/waveform_doppler.cpp);
# prints the markdown table and draws docs/figures/waveform_doppler.png with gnuplot.
#   bash tools/validation/waveform_doppler.sh [BUILD_DIR] [OUT_DIR]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$root/build}"
out="${2:-$root/out/waveform_doppler}"
mkdir -p "$out"
# USBL_REUSE=1 redraws the figure from an earlier run's CSV.
if [ "${USBL_REUSE:-0}" != 1 ]; then
  "$build/tools/waveform_doppler" --csv "$out/waveform_doppler.csv" | tee "$out/waveform_doppler.md"
fi
csv="$out/waveform_doppler.csv"
sel() { awk -F, -v w="$1" 'NR > 1 && $1 == "\"" w "\"" {print $2, $6 * 1e9, $7}' "$csv" | sort -g > "$out/$2.dat"; }
sel "lfm 20-24 kHz 4 ms" lfm4
sel "hfm 20-24 kHz 4 ms" hfm4
sel "lfm 18-30 kHz 40 ms" lfm40
sel "hfm 18-30 kHz 40 ms" hfm40
sel "bpsk 24 kHz 31 chips at 4 kHz" bpsk
gnuplot <<GP
set terminal pngcairo size 1100,450 font ",10"
set output "$root/docs/figures/waveform_doppler.png"
set multiplot layout 1,2
set grid
set key top center
set xlabel "radial speed (m/s, + closing)"
set ylabel "peak time - (t_i + coupling (eta - 1)) (ns)"
set title "Timing left after the coupling correction"
plot "$out/lfm4.dat" u 1:2 w lp t "lfm 20-24 kHz 4 ms", "$out/hfm4.dat" u 1:2 w lp t "hfm 20-24 kHz 4 ms", \
     "$out/lfm40.dat" u 1:2 w lp t "lfm 18-30 kHz 40 ms", "$out/hfm40.dat" u 1:2 w lp t "hfm 18-30 kHz 40 ms", \
     "$out/bpsk.dat" u 1:2 w lp t "bpsk 31 chips"
set ylabel "matched-filter peak against at rest (dB)"
set title "Peak loss"
set key bottom center
plot "$out/lfm4.dat" u 1:3 w lp t "lfm 4 ms", "$out/hfm4.dat" u 1:3 w lp t "hfm 4 ms", \
     "$out/lfm40.dat" u 1:3 w lp t "lfm 40 ms", "$out/hfm40.dat" u 1:3 w lp t "hfm 40 ms", "$out/bpsk.dat" u 1:3 w lp t "bpsk"
unset multiplot
GP
echo "wrote $root/docs/figures/waveform_doppler.png"
