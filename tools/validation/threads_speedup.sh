#!/usr/bin/env bash
# Two threads against one on one recording (docs/throughput.md, "Two threads"): wall time
# (best of N), process CPU (user + system, best of N; both to the microsecond), peak RSS, and whether the fixes files
# are byte-identical, for `usbl process --threads 1` and `--threads T` run alternately as
# child processes. Prints one line per figure.
#   bash tools/validation/threads_speedup.sh [BUILD_DIR] [OUT_DIR]
# Environment: REPEAT (default 5), THREADS (default 2), USBL (the program, default
# BUILD_DIR/apps/usbl), WAV and CONFIG (an existing
# recording and its system.yaml; default: the 180 s, 0.2 s-ping recording of
# docs/throughput.md, simulated once into OUT_DIR, 278 MB). About 2 s per run on an idle
# 2-core machine; the wall-clock figures mean something only on an idle machine, the CPU
# ratio (the work the split adds) much less disturbed by load.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$root/build}"
out="$(mkdir -p "${2:-/tmp/usbl_threads_speedup}" && cd "${2:-/tmp/usbl_threads_speedup}" && pwd)"
usbl="${USBL:-$build/apps/usbl}"
[ -x "$usbl" ] || { echo "threads_speedup.sh: $usbl not built" >&2; exit 1; }
repeat="${REPEAT:-5}"
threads="${THREADS:-2}"
if [ -z "${WAV:-}" ]; then
  rec="$out/rec180"
  if [ ! -f "$rec/recording.wav" ]; then
    # The benchmark scenario at 3 minutes with one ping every 0.2 s (900 pings, 1800 fixes).
    sed -n '/<<YAML/,/^YAML/p' "$root/tools/bench_scaling.sh" | sed '1d;$d' |
      sed 's/${minutes}/3/g; s/interval_s: 1.0, count: ${pings}/interval_s: 0.2, count: 900/' > "$out/s180.yaml"
    grep -q 'interval_s: 0.2, count: 900' "$out/s180.yaml" || { echo "threads_speedup.sh: scenario not made" >&2; exit 1; }
    "$usbl" simulate --scenario "$out/s180.yaml" --out "$rec" > /dev/null
  fi
  WAV="$rec/recording.wav"
  CONFIG="$rec/system.yaml"
fi
: "${CONFIG:?threads_speedup.sh: CONFIG must be given with WAV}"

best() { sort -g | head -1; }
# One child process: "threads wall_s user_s sys_s maxrss_kb" appended to runs.txt. Wall from
# time.perf_counter and CPU from the child's rusage (microseconds), where /usr/bin/time
# prints 10 ms steps, a few percent of a 0.3 s run.
run_once() {
  /usr/bin/python3 - "$@" <<'PY'
import os, subprocess, sys, time
t, runs, err = sys.argv[1], sys.argv[2], sys.argv[3]
with open(err, "w") as stderr:
    start = time.perf_counter()
    child = subprocess.Popen(sys.argv[4:], stdout=subprocess.DEVNULL, stderr=stderr)
    _, status, usage = os.wait4(child.pid, 0)
    wall = time.perf_counter() - start
with open(runs, "a") as f:
    f.write(f"{t} {wall:.6f} {usage.ru_utime:.6f} {usage.ru_stime:.6f} {usage.ru_maxrss}\n")
sys.exit(os.waitstatus_to_exitcode(status))
PY
}
: > "$out/runs.txt"
for ((k = 1; k <= repeat; ++k)); do
  for t in 1 "$threads"; do
    run_once "$t" "$out/runs.txt" "$out/stderr_$t.txt" \
      "$usbl" process --config "$CONFIG" --wav "$WAV" --out "$out/fixes_$t.csv" --threads "$t"
  done
done
wall1=$(awk '$1 == 1 {print $2}' "$out/runs.txt" | best)
wallT=$(awk -v t="$threads" '$1 == t {print $2}' "$out/runs.txt" | best)
cpu1=$(awk '$1 == 1 {print $3 + $4}' "$out/runs.txt" | best)
cpuT=$(awk -v t="$threads" '$1 == t {print $3 + $4}' "$out/runs.txt" | best)
rss1=$(awk '$1 == 1 {print $5}' "$out/runs.txt" | sort -g | tail -1)
rssT=$(awk -v t="$threads" '$1 == t {print $5}' "$out/runs.txt" | sort -g | tail -1)
identical=no
cmp -s "$out/fixes_1.csv" "$out/fixes_$threads.csv" && identical=yes
echo "recording: $WAV ($(awk -F, 'NR > 1' "$out/fixes_1.csv" | wc -l) fixes), best of $repeat, load: $(uptime | sed 's/.*load average: //')"
echo "wall_s threads=1: $wall1"
echo "wall_s threads=$threads: $wallT"
echo "speedup (wall, threads=1 / threads=$threads): $(awk -v a="$wall1" -v b="$wallT" 'BEGIN {printf "%.3f", a / b}')"
echo "cpu_s threads=1: $cpu1"
echo "cpu_s threads=$threads: $cpuT"
echo "cpu_overhead (threads=$threads / threads=1): $(awk -v a="$cpuT" -v b="$cpu1" 'BEGIN {printf "%.3f", a / b}')"
echo "peak_rss_kb threads=1: $rss1"
echo "peak_rss_kb threads=$threads: $rssT"
echo "fixes byte-identical: $identical"
[ "$identical" = yes ]
