# Shared by the CLI test scripts (sourced). Needs $granmix and a $failures counter.

# expect_error "needle" args...: granmix args must exit non-zero with needle on stderr.
expect_error() {
  local needle=$1; shift
  local out rc
  out=$("$granmix" "$@" 2>&1 >/dev/null); rc=$?
  if [ "$rc" -eq 0 ]; then echo "FAIL: granmix $* exited 0"; failures=$((failures+1)); return; fi
  if [[ "$out" != *"$needle"* ]]; then echo "FAIL: granmix $*: stderr lacks '$needle': $out"; failures=$((failures+1)); return; fi
  echo "ok: granmix $* -> rc=$rc: $out"
}
