# Sourced by the CLI tests: `granmix` is the CLI given as $1 (absolute), the test runs in a
# fresh scratch directory removed on exit (runs never write into the caller's directory) after
# every file granmix wrote there was scanned for NaN, inf and null,
# `failures` counts what failed, and the helpers of common.sh (expect_error, ...) are loaded.
set -u
cli_tests_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
granmix=$(realpath "$1")
tmp=$(mktemp -d)
# Every file granmix writes is listed here (core/src/files.cpp's test hook); on exit the list is
# scanned for NaN, inf and null (scan_outputs.py) and the test fails if any is found.
export GRANMIX_OUTPUT_LOG="$tmp/.granmix-outputs"
finish_scratch() {
  local rc=$?
  cd / || true
  /usr/bin/python3 "$cli_tests_dir/scan_outputs.py" "$GRANMIX_OUTPUT_LOG" || rc=1
  rm -rf "$tmp"
  exit "$rc"
}
trap finish_scratch EXIT
cd "$tmp" || exit 1
failures=0
# shellcheck source=common.sh
source "$cli_tests_dir/common.sh"
