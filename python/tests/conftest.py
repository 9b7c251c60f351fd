"""Every file the Python tests make granmix write (the library in this process and the CLI
they call) is listed through GRANMIX_OUTPUT_LOG (core/src/files.cpp's test hook) and
scanned at the end of the session for NaN, inf and null, as the CLI tests do
(tests/cli/scan_outputs.py)."""
import importlib.util
import os
import pathlib
import tempfile

import pytest

_SCANNER = pathlib.Path(__file__).resolve().parents[2] / "tests" / "cli" / "scan_outputs.py"


@pytest.fixture(scope="session", autouse=True)
def scan_every_output():
    log = tempfile.NamedTemporaryFile(prefix="granmix-outputs-", suffix=".log", delete=False)
    log.close()
    os.environ["GRANMIX_OUTPUT_LOG"] = log.name
    yield
    spec = importlib.util.spec_from_file_location("scan_outputs", _SCANNER)
    scanner = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(scanner)
    paths = sorted(set(line.strip() for line in open(log.name) if line.strip()))
    problems = [f"{p}: {problem}" for p in paths if os.path.isfile(p) for problem in scanner.scan(p)]
    os.unlink(log.name)
    assert not problems, "non-finite numbers or nulls in granmix outputs:\n" + "\n".join(problems[:20])
