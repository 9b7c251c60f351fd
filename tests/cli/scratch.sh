# Sourced by the CLI tests: `granmix` is the CLI given as $1 (absolute), the test runs in a
# fresh scratch directory removed on exit (runs never write into the caller's directory),
# `failures` counts what failed, and the helpers of common.sh (expect_error, ...) are loaded.
set -u
cli_tests_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
granmix=$(realpath "$1")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp" || exit 1
failures=0
# shellcheck source=common.sh
source "$cli_tests_dir/common.sh"
