#!/usr/bin/env bash
# HFM against LFM (and the codes) under Doppler, noise-free at -15..15 m/s and at 20 dB after
# the matched filter (tools/waveform_doppler.cpp): the raw peak shift, what the front end's
# known-speed correction leaves, the peak loss and the timing spread; prints the markdown
# table and draws docs/figures/waveforms/hfm_vs_lfm_doppler.png.
#   bash tools/validation/waveform_doppler.sh [BUILD_DIR] [OUT_DIR]
# About 6 min on the shared 2-core machine (40 s of CPU); TRIALS (100) and SNR_DB (20) as
# environment variables.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$root/build}"
out="${2:-$root/out/waveform_doppler}"
mkdir -p "$out"
# USBL_REUSE=1 redraws the figure from an earlier run's CSVs.
if [ "${USBL_REUSE:-0}" != 1 ]; then
  "$build/tools/waveform_doppler" --csv "$out/waveform_doppler.csv" --noise-csv "$out/waveform_doppler_noise.csv" \
    --trials "${TRIALS:-100}" --snr-db "${SNR_DB:-20}" --noise-speeds 0,3,10,15 | tee "$out/waveform_doppler.md"
fi
/usr/bin/python3 "$root/tools/validation/waveforms/plot_doppler.py" "$out/waveform_doppler.csv" \
  "$out/waveform_doppler_noise.csv" "$root/docs/figures/waveforms/hfm_vs_lfm_doppler.png"
