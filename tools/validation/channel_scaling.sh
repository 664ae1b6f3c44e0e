#!/usr/bin/env bash
# CPU of the front end against the channel count (docs/throughput.md, "Channels"): the
# scenario of tools/bench_scaling.sh (192 kHz PCM16, both transponders, one ping per second)
# with three arrays: the 4-element cross (0.3 m), the 5-element pyramid (3-D, docs/geometry.md
# "3-D arrays") and an 8-element planar ring (radius 0.15 m). For each, the front end's thread
# CPU and the streaming bound's (process_benchmark, best of REPEAT), the CPU per channel
# against the cross's, and the peak RSS of `usbl process` (/usr/bin/time). One line per array.
#   bash tools/validation/channel_scaling.sh [BUILD_DIR] [OUT_DIR]
# Environment: MINUTES (default 1), REPEAT (default 3). About 10 s of CPU per minute of audio.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$root/build}"
out="$(mkdir -p "${2:-/tmp/usbl_channel_scaling}" && cd "${2:-/tmp/usbl_channel_scaling}" && pwd)"
usbl="$build/apps/usbl"
bench="$build/tools/process_benchmark"
for program in "$usbl" "$bench"; do
  [ -x "$program" ] || { echo "channel_scaling.sh: $program not built" >&2; exit 1; }
done
minutes="${MINUTES:-1}"
repeat="${REPEAT:-3}"
declare -A arrays
arrays[cross4]='cross_spacing_m: 0.3'
arrays[pyramid5]='elements_m: [[0.0223, 0.0223, -0.0147], [-0.0223, 0.0223, -0.0147], [-0.0223, -0.0223, -0.0147], [0.0223, -0.0223, -0.0147], [0.0, 0.0, 0.0588]]'
ring=""
for k in 0 1 2 3 4 5 6 7; do
  ring+=$(awk -v k="$k" 'BEGIN {a = k * atan2(1, 1); printf "%s[%.6f, %.6f, 0.0]", (k ? ", " : ""), 0.15 * cos(a), 0.15 * sin(a)}')
done
arrays[ring8]="elements_m: [$ring]"
echo "channel_scaling.sh: $minutes min, best of $repeat, load at start: $(uptime | sed 's/.*load average: //')"
per_channel_4=""
for name in cross4 pyramid5 ring8; do
  scenario="$out/$name.yaml"
  sed -n '/<<YAML/,/^YAML/p' "$root/tools/bench_scaling.sh" | sed '1d;$d' |
    sed "s/\${minutes}/$minutes/g; s/\${pings}/$((minutes * 60))/g; s|cross_spacing_m: 0.3|${arrays[$name]}|" > "$scenario"
  rec="$out/rec_$name"
  [ -f "$rec/recording.wav" ] || "$usbl" simulate --scenario "$scenario" --out "$rec" > /dev/null
  line=$("$bench" --config "$rec/system.yaml" --wav "$rec/recording.wav" --repeat "$repeat")
  channels=$(sed 's/.*"channels": \([0-9]*\).*/\1/' <<< "$line")
  cpu=$(sed 's/.*"process_cpu_s": \([0-9.]*\).*/\1/' <<< "$line")
  bound=$(sed 's/.*"bound_cpu_s": \([0-9.]*\).*/\1/' <<< "$line")
  ok=$(sed 's/.*"fixes_ok": \([0-9]*\).*/\1/' <<< "$line")
  fixes=$(sed 's/.*"fixes": \([0-9]*\).*/\1/' <<< "$line")
  /usr/bin/time -f "%M" -o "$out/rss_$name.txt" "$usbl" process --config "$rec/system.yaml" --wav "$rec/recording.wav" \
    --out "$out/fixes_$name.csv" > /dev/null
  per_channel=$(awk -v a="$cpu" -v c="$channels" 'BEGIN {printf "%.4f", a / c}')
  [ -n "$per_channel_4" ] || per_channel_4=$per_channel
  echo "$name: channels $channels, fixes ok $ok/$fixes, front end CPU ${cpu} s, per channel ${per_channel} s" \
    "($(awk -v a="$per_channel" -v b="$per_channel_4" 'BEGIN {printf "%.2f", a / b}')x the cross's)," \
    "bound CPU ${bound} s, ratio to bound $(awk -v a="$cpu" -v b="$bound" 'BEGIN {printf "%.2f", a / b}')," \
    "peak RSS $(awk '{printf "%.1f", $1 / 1024}' "$out/rss_$name.txt") MB"
done
echo "channel_scaling.sh: load at end: $(uptime | sed 's/.*load average: //')"
