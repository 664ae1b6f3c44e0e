#!/usr/bin/env bash
# Moving-array validation of each reply waveform: the paper Section V scenario with both
# transponders' replies replaced by hfm, bpsk or file (templates from
# tools/validation/waveforms/make_templates.py), run through motion_sweep.sh (simulate,
# process with and without motion correction, least-squares calibration).
#   bash tools/validation/waveform_sweep.sh [BUILD_DIR] [OUT_DIR] [SPEEDS...]
# Defaults: build, out/waveform_sweep, speeds 1 3 m/s, WAVEFORMS="hfm bpsk bpsk_chips file".
# About 3 min per speed and waveform on a shared 2-core machine.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$root/build}"
out="$(mkdir -p "${2:-$root/out/waveform_sweep}" && cd "${2:-$root/out/waveform_sweep}" && pwd)"
shift $(( $# > 2 ? 2 : $# ))
speeds=("$@")
[ ${#speeds[@]} -eq 0 ] && speeds=(1 3)
/usr/bin/python3 "$root/tools/validation/waveforms/make_templates.py" "$out"
base="$root/scenarios/paper_section_v.yaml"
t1_lfm='{type: lfm, f_start_hz: 12000, f_end_hz: 16000, duration_s: 0.005}'
t2_lfm='{type: lfm, f_start_hz: 17500, f_end_hz: 21500, duration_s: 0.005}'
declare -A t1 t2
t1[hfm]='{type: hfm, f_start_hz: 12000, f_end_hz: 16000, duration_s: 0.005}'
t2[hfm]='{type: hfm, f_start_hz: 17500, f_end_hz: 21500, duration_s: 0.005}'
t1[bpsk]='{type: bpsk, f_hz: 14000, chip_rate_hz: 2000, mseq_degree: 4}'
t2[bpsk]='{type: bpsk, f_hz: 19500, chip_rate_hz: 2000, mseq_degree: 4}'
# A given chip list: Barker 13 (6.5 ms at 2 kHz).
t1[bpsk_chips]='{type: bpsk, f_hz: 14000, chip_rate_hz: 2000, chips: [1, 1, 1, 1, 1, -1, -1, 1, 1, -1, 1, -1, 1]}'
t2[bpsk_chips]='{type: bpsk, f_hz: 19500, chip_rate_hz: 2000, chips: [1, 1, 1, 1, 1, -1, -1, 1, 1, -1, 1, -1, 1]}'
t1[file]="{type: file, path: $out/t1_template.wav, taper_fraction: 0.05}"
t2[file]="{type: file, path: $out/t2_template.wav, taper_fraction: 0.05}"
for w in ${WAVEFORMS:-hfm bpsk bpsk_chips file}; do
  scenario="$out/paper_$w.yaml"
  sed -e "s|$t1_lfm|${t1[$w]}|" -e "s|$t2_lfm|${t2[$w]}|" "$base" > "$scenario"
  grep -q "type: ${w%_chips}" "$scenario" || { echo "waveform_sweep: replies not replaced in $scenario" >&2; exit 1; }
  echo "### $w"
  USBL_SWEEP_SCENARIO="$scenario" bash "$root/tools/validation/motion_sweep.sh" "$build" "$out/$w" "${speeds[@]}"
done
