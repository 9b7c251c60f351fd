# Sourced by the CLI tests: `granmix` is the CLI given as $1 (absolute), the test runs in a
# fresh scratch directory removed on exit (runs never write into the caller's directory),
# and `failures` counts what failed.
set -u
granmix=$(realpath "$1")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp" || exit 1
failures=0
