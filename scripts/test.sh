#!/usr/bin/env bash
# The README's second command (and what .ci/run calls): installs dependencies,
# builds with warnings as errors, and runs the whole test suite with ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh -DGRANMIX_WERROR=ON
cd build
ctest --output-on-failure -j"$(nproc)" --timeout 900
