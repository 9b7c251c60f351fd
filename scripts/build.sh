#!/usr/bin/env bash
# Configures and builds granmix into build/ (binaries in build/bin).
# Extra arguments go to the CMake configure step. GRANMIX_BUILD_TARGETS="granmix ..." builds
# only those targets (the main job builds just the CLI: minutes, not the whole test suite).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DPython3_EXECUTABLE=/usr/bin/python3 "$@"
if [ -n "${GRANMIX_BUILD_TARGETS:-}" ]; then
  # shellcheck disable=SC2086
  cmake --build build -j"$(nproc)" --target $GRANMIX_BUILD_TARGETS
else
  cmake --build build -j"$(nproc)"
fi
