#!/usr/bin/env bash
# README command 2: install what is missing, build, and run the whole test suite with ctest.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
usbl_install_packages
usbl_build
ctest --test-dir "$USBL_BUILD_DIR" --output-on-failure -j "$(nproc)"
