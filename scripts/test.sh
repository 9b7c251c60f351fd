#!/usr/bin/env bash
# The README's second command (and what .ci/run calls): installs dependencies,
# builds with warnings as errors, and runs the whole test suite with ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh -DGRANMIX_WERROR=ON
(cd build && ctest --output-on-failure -j"$(nproc)" --timeout 900)

# The same code under AddressSanitizer + UndefinedBehaviorSanitizer + float-cast-overflow
# (stopping at the first report): the unit tests (fuzzers of the trajectory readers
# included) and the CLI tests of bad input, files and trajectories. GRANMIX_SKIP_SANITIZE=1
# skips it for a quick local run; CI runs it.
if [ "${GRANMIX_SKIP_SANITIZE:-0}" != 1 ]; then
  cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPython3_EXECUTABLE=/usr/bin/python3 \
    -DGRANMIX_SANITIZE=ON -DGRANMIX_BUILD_PYTHON=OFF -DGRANMIX_BUILD_BENCH=OFF -DGRANMIX_WERROR=ON
  cmake --build build-sanitize -j"$(nproc)" --target granmix granmix_core_tests granmix_theory_tests \
    granmix_sim_tests granmix_fitting_tests granmix_workflows_tests
  (cd build-sanitize && GRANMIX_FUZZ_CASES=150 GRANMIX_CLI_FUZZ_CASES=30 ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1 \
    ctest --output-on-failure -j"$(nproc)" --timeout 900 \
    -R "^(core|theory|sim|fitting|workflows)/|^cli/(fuzz_every_text_input|output_and_input_safety|trajectory_output|analyze_trajectories|sample_errors_and_outputs|chi_tables_carry_their_model|fit_temperature_chi_model|dsmc_and_sonine|gsd_trajectories|four_formats_one_analysis)$" \
    -E "^sim/(DSMC reference|Delta model, dilute)")
fi
