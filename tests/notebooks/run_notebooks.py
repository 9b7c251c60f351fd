#!/usr/bin/python3
"""Executes the notebooks with nbclient under /usr/bin/python3 (outputs are not
written back: notebooks stay stripped in git) and checks that each wrote its PNGs.
Usage: run_notebooks.py NOTEBOOK_DIR FIGURE_DIR"""
import glob
import os
import sys
import time

import nbformat
from nbclient import NotebookClient

notebook_dir, figures = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
os.makedirs(figures, exist_ok=True)
os.environ["GRANMIX_FIGURES"] = figures
# Every file granmix writes from the notebooks is listed (core/src/files.cpp's test hook) and
# scanned at the end for NaN, inf and null, as in the CLI and Python tests.
output_log = os.path.join(figures, ".granmix-outputs")
if os.path.exists(output_log):
    os.remove(output_log)
os.environ["GRANMIX_OUTPUT_LOG"] = output_log
failed = 0
for path in sorted(glob.glob(os.path.join(notebook_dir, "0*.ipynb"))):
    name = os.path.basename(path)
    before = set(glob.glob(os.path.join(figures, "*.png")))
    start = time.time()
    book = nbformat.read(path, as_version=4)
    # Notebooks call the library (granmix.run_scan, run_coexistence, ...), never the CLI.
    shelled = [k for k, c in enumerate(book.cells) if c.cell_type == "code" and
               any(word in c.source for word in ("subprocess", "os.system", "os.popen", "GRANMIX_CLI"))]
    if shelled:
        print(f"FAIL: {name} shells out (cells {shelled}): call the granmix package instead")
        failed += 1
        continue
    try:
        NotebookClient(book, timeout=600, kernel_name="python3", resources={"metadata": {"path": figures}}).execute()
    except Exception as error:  # report and go on with the other notebooks
        print(f"FAIL: {name}: {error}")
        failed += 1
        continue
    prefix = name.split("-")[0]
    pngs = [p for p in glob.glob(os.path.join(figures, prefix + "-*.png")) if os.path.getsize(p) > 1000]
    if not pngs:
        print(f"FAIL: {name} wrote no figure")
        failed += 1
    print(f"ok: {name} in {time.time() - start:.0f} s, figures: {[os.path.basename(p) for p in pngs]}")
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "cli"))
import scan_outputs  # noqa: E402

if os.path.exists(output_log):
    for out in sorted(set(line.strip() for line in open(output_log) if line.strip())):
        if os.path.isfile(out):
            for problem in scan_outputs.scan(out):
                print(f"FAIL: output {out}: {problem}")
                failed += 1
print(f"{failed} failed")
sys.exit(1 if failed else 0)
