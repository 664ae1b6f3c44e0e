#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan) and runs each for a bounded time
# on a copy of the committed seed corpus. Usage: scripts/run_fuzz.sh [seconds-per-target]
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
usbl_install_packages clang-14 libclang-rt-14-dev
seconds="${1:-30}"
build="$USBL_ROOT/build-fuzz"
CXX=clang++-14 CC=clang-14 cmake -S "$USBL_ROOT" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DUSBL_FUZZ=ON -DUSBL_BUILD_TESTS=OFF -DUSBL_BUILD_BENCHMARKS=OFF >&2
targets=(${USBL_FUZZ_TARGETS:-fuzz_config fuzz_navigation fuzz_fixes fuzz_wav fuzz_nmea_navigation fuzz_geodetic_navigation fuzz_vendor_log fuzz_reference_track})
cmake --build "$build" -j "$(nproc)" --target "${targets[@]}" >&2
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
for target in "${targets[@]}"; do
  corpus_name="${target#fuzz_}"
  mkdir -p "$work/$corpus_name" "$work/artifacts"
  cp "$USBL_ROOT/fuzz/corpus/$corpus_name/"* "$work/$corpus_name/"
  echo "fuzz: $target for ${seconds} s" >&2
  # -rss_limit_mb and -timeout turn memory blow-ups and hangs into failures.
  "$build/fuzz/$target" "$work/$corpus_name" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout="${USBL_FUZZ_TIMEOUT_S:-10}" \
    -artifact_prefix="$work/artifacts/$target-" -print_final_stats=1 2>"$work/$target.log" || {
      tail -n 40 "$work/$target.log" >&2
      mkdir -p "$USBL_ROOT/out/fuzz-findings"
      cp "$work/artifacts/"* "$USBL_ROOT/out/fuzz-findings/" 2>/dev/null || true
      echo "fuzz: $target FAILED (input saved in out/fuzz-findings/)" >&2
      exit 1
    }
  grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$work/$target.log" | sed "s/^/fuzz: $target /" >&2
done
echo "fuzz: all ${#targets[@]} targets ran ${seconds} s each without a crash, hang or leak" >&2
