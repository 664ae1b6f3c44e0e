#!/usr/bin/env bash
# Builds the whole project with AddressSanitizer + UndefinedBehaviorSanitizer (gcc) and
# runs the test suite under them. Any leak, overflow or undefined behaviour fails a test.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
usbl_install_packages
USBL_BUILD_DIR="$USBL_ROOT/build-asan" usbl_build -DCMAKE_BUILD_TYPE=RelWithDebInfo -DUSBL_SANITIZE=ON \
  -DUSBL_BUILD_BENCHMARKS=OFF
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
ctest --test-dir "$USBL_ROOT/build-asan" --output-on-failure -j "$(nproc)"
