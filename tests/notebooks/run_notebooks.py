#!/usr/bin/python3
"""Executes the notebooks with nbclient under /usr/bin/python3 and checks that each wrote its
figures. The notebooks stay stripped in git; their executed form lives in docs/notebooks/ as
Markdown with the figures (SVG), rendered from the small size the tests run:

  --render DOCS_DIR  writes DOCS_DIR/<notebook>.md and DOCS_DIR/figures/ (after a change:
                     PYTHONPATH=build/python GRANMIX_NOTEBOOK_SIZE=small /usr/bin/python3 \
                     tests/notebooks/run_notebooks.py notebooks figures --render docs/notebooks)
  --check DOCS_DIR   fails when a stored rendering differs from this execution (stale docs)

The git revision a notebook prints is written as <git revision>, so a commit alone does not
make a rendering stale. Usage: run_notebooks.py NOTEBOOK_DIR FIGURE_DIR [--render|--check DIR]"""
import difflib
import glob
import os
import re
import shutil
import sys
import time

import nbformat
from nbclient import NotebookClient

notebook_dir, figures = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
mode, docs = (sys.argv[3], os.path.abspath(sys.argv[4])) if len(sys.argv) > 4 else (None, None)
if mode not in (None, "--render", "--check"):
    sys.exit(f"unknown option {mode}: --render DIR or --check DIR")


def render(book, name, figure_paths):
    """The executed notebook as Markdown, its figures linked from figures/ (SVG copies)."""
    from nbconvert import MarkdownExporter
    body, _ = MarkdownExporter().from_notebook_node(book)
    body = re.sub(r"\b[0-9a-f]{40}(-dirty)?\b", "<git revision>", body)
    stem = os.path.splitext(name)[0]
    lines = [f"<!-- rendered by tests/notebooks/run_notebooks.py from notebooks/{name}; do not edit -->", "",
             body.rstrip(), "", "## Figures", ""]
    lines += [f"![{os.path.basename(p)}](figures/{os.path.basename(p)})" for p in figure_paths]
    return stem + ".md", "\n".join(lines) + "\n"
os.makedirs(figures, exist_ok=True)
os.environ["GRANMIX_FIGURES"] = figures
# Byte-stable figures: matplotlib writes no date into SVG/PDF under SOURCE_DATE_EPOCH and
# derives the SVG's element ids from svg.hashsalt instead of a random UUID, so a re-rendering
# changes a figure's file only when the figure changes.
os.environ["SOURCE_DATE_EPOCH"] = "0"
mplconfig = os.path.join(figures, ".mplconfig")
os.makedirs(mplconfig, exist_ok=True)
with open(os.path.join(mplconfig, "matplotlibrc"), "w") as rc:
    rc.write("svg.hashsalt : granmix\n")
os.environ["MPLCONFIGDIR"] = mplconfig
# The kernels run in the figure directory: a relative PYTHONPATH (build/python) must not break them.
os.environ["PYTHONPATH"] = os.pathsep.join(os.path.abspath(p) for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p)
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
    svgs = sorted(os.path.splitext(p)[0] + ".svg" for p in pngs)
    missing = [os.path.basename(p) for p in svgs if not os.path.exists(p)]
    if missing:
        print(f"FAIL: {name}: no vector copy of {missing} (save every figure as PNG and SVG)")
        failed += 1
    if mode and not missing:
        md_name, text = render(book, name, svgs)
        stored = os.path.join(docs, md_name)
        if mode == "--render":
            os.makedirs(os.path.join(docs, "figures"), exist_ok=True)
            with open(stored, "w") as out:
                out.write(text)
            for p in svgs:
                shutil.copy(p, os.path.join(docs, "figures", os.path.basename(p)))
            print(f"rendered: {stored}")
        else:
            old = open(stored).read() if os.path.exists(stored) else ""
            if old != text:
                diff = list(difflib.unified_diff(old.splitlines(), text.splitlines(), "stored", "fresh", lineterm="", n=1))
                print(f"FAIL: {stored} is stale (or missing); first differences:")
                print("\n".join(diff[:24]))
                print("re-render: PYTHONPATH=build/python GRANMIX_NOTEBOOK_SIZE=small /usr/bin/python3 "
                      "tests/notebooks/run_notebooks.py notebooks figures --render docs/notebooks")
                failed += 1
            missing_figures = [os.path.basename(p) for p in svgs
                               if not os.path.exists(os.path.join(docs, "figures", os.path.basename(p)))]
            if missing_figures:
                print(f"FAIL: {docs}/figures lacks {missing_figures}")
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
