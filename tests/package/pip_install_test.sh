#!/usr/bin/env bash
# `pip install --no-build-isolation .` of this tree into a fresh venv (with the system's
# NumPy), then `import granmix` and the README's Python snippet, run as written, from
# outside the source tree. Usage: pip_install_test.sh SOURCE_DIR CMAKE_BUILD_DIR
# (CMAKE_BUILD_DIR is reused across runs, GRANMIX_PIP_BUILD_DIR, so a rerun is incremental).
set -eu
src=$(realpath "$1")
export GRANMIX_PIP_BUILD_DIR=$(realpath -m "$2")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
/usr/bin/python3 -m venv --system-site-packages "$tmp/venv"
# In place, as a user runs it: setuptools' own files (build/lib.*, *.egg-info) are git-ignored.
"$tmp/venv/bin/python" -m pip install --quiet --no-build-isolation --no-deps --no-cache-dir "$src"
cd "$tmp"
# Imported from the venv's site-packages, not from a build tree.
where=$("$tmp/venv/bin/python" -c "import granmix, os; print(os.path.dirname(granmix.__file__))")
case "$where" in "$tmp/venv/"*) ;; *) echo "FAIL: granmix imported from $where, not the venv"; exit 1 ;; esac
"$tmp/venv/bin/python" -c "import granmix; assert granmix.__version__, 'no version'; print('granmix', granmix.__version__, 'from', granmix.__file__)"
# The README's Python block (the one of the 'Library use (Python)' section), as written.
awk '/^## Library use \(Python\)/{s=1} s && /^```python/{f=1;next} f && /^```/{exit} f' "$src/README.md" > snippet.py
[ -s snippet.py ] || { echo "FAIL: no Python snippet found in README.md"; exit 1; }
"$tmp/venv/bin/python" snippet.py
echo "ok: pip install, import and the README snippet"
