#!/usr/bin/env bash
# Peak memory of `usbl process` against recording length (docs/throughput.md, "Memory and
# length"): the recordings of tools/bench_scaling.sh (4-element cross, 192 kHz PCM16, both
# transponders, one ping per second) of each length, simulated (peak RSS of `usbl simulate`
# too: it renders and writes in blocks), then processed on 1 and THREADS threads under
# /usr/bin/time; the two fixes files are compared byte for byte. One line per length; each
# recording is deleted after its line unless KEEP_RECORDINGS=1 (60 min is 5.5 GB: check df).
#   bash tools/validation/memory_length.sh [BUILD_DIR] [OUT_DIR] [MINUTES...]   default 1 10 60
# About 1.5 s of CPU per minute of audio to simulate and 0.2 s per thread count to process.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$root/build}"
out="$(mkdir -p "${2:-/tmp/usbl_memory_length}" && cd "${2:-/tmp/usbl_memory_length}" && pwd)"
shift $(( $# > 2 ? 2 : $# ))
minutes_list=("$@")
[ ${#minutes_list[@]} -gt 0 ] || minutes_list=(1 10 60)
usbl="$build/apps/usbl"
[ -x "$usbl" ] || { echo "memory_length.sh: $usbl not built" >&2; exit 1; }
threads="${THREADS:-2}"
mb() { awk '{printf "%.1f", $1 / 1024}' "$1"; }
for minutes in "${minutes_list[@]}"; do
  scenario="$out/scenario_${minutes}min.yaml"
  sed -n '/<<YAML/,/^YAML/p' "$root/tools/bench_scaling.sh" | sed '1d;$d' |
    sed "s/\${minutes}/$minutes/g; s/\${pings}/$((minutes * 60))/g" > "$scenario"
  rec="$out/rec_${minutes}min"
  if [ ! -f "$rec/recording.wav" ]; then
    /usr/bin/time -f "%M %U %e" -o "$out/sim_${minutes}.txt" "$usbl" simulate --scenario "$scenario" --out "$rec" > /dev/null
  else
    echo "0 0 0" > "$out/sim_${minutes}.txt"
  fi
  for t in 1 "$threads"; do
    /usr/bin/time -f "%M %U %S %e" -o "$out/proc_${minutes}_$t.txt" "$usbl" process --config "$rec/system.yaml" \
      --wav "$rec/recording.wav" --out "$out/fixes_${minutes}_$t.csv" --threads "$t" > /dev/null
  done
  identical=no
  cmp -s "$out/fixes_${minutes}_1.csv" "$out/fixes_${minutes}_$threads.csv" && identical=yes
  fixes=$(awk -F, 'NR > 1' "$out/fixes_${minutes}_1.csv" | wc -l)
  echo "${minutes} min: $(du -h "$rec/recording.wav" | cut -f1) file, $fixes fixes;" \
    "simulate peak RSS $(mb "$out/sim_${minutes}.txt") MB ($(awk '{print $2}' "$out/sim_${minutes}.txt") s user);" \
    "process threads=1 peak RSS $(mb "$out/proc_${minutes}_1.txt") MB, $(awk '{print $2 + $3}' "$out/proc_${minutes}_1.txt") s CPU;" \
    "threads=$threads peak RSS $(mb "$out/proc_${minutes}_$threads.txt") MB, $(awk '{print $2 + $3}' "$out/proc_${minutes}_$threads.txt") s CPU;" \
    "fixes identical: $identical; load $(uptime | sed 's/.*load average: //')"
  [ "${KEEP_RECORDINGS:-0}" = 1 ] || rm -rf "$rec"
done
