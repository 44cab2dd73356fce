#!/usr/bin/env python3
"""Set up the project's virtual environment and run its jobs (stdlib only).

    python3 dev.py demo    set up .venv, then plan, fly, evaluate and draw scenarios/demo.yaml
    python3 dev.py test    set up .venv, then ruff check, ruff format --check and the tests
    python3 dev.py bench   set up .venv, then run the benchmarks

The environment is (re)installed from pyproject.toml when pyproject.toml changes.
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parent
VENV = ROOT / ".venv"
BIN = VENV / ("Scripts" if os.name == "nt" else "bin")
PY = BIN / "python"


def run(*cmd: str | Path) -> None:
    print("+", " ".join(str(c) for c in cmd), flush=True)
    rc = subprocess.call([str(c) for c in cmd], cwd=ROOT)
    if rc != 0:
        sys.exit(rc)


def setup() -> None:
    stamp = VENV / ".skysweep-installed"
    want = hashlib.sha256((ROOT / "pyproject.toml").read_bytes()).hexdigest()
    if stamp.exists() and stamp.read_text().strip() == want and PY.exists():
        return
    if not PY.exists():
        print(f"creating {VENV}", flush=True)
        venv.EnvBuilder(with_pip=True, clear=True).create(VENV)
    run(PY, "-m", "pip", "install", "--quiet", "--upgrade", "pip")
    run(PY, "-m", "pip", "install", "--quiet", "-e", ".[lkh,test]")
    stamp.write_text(want + "\n")


def main(argv: list[str]) -> int:
    job = argv[0] if argv else "help"
    if job not in ("demo", "test", "bench", "setup"):
        print(__doc__)
        return 0 if job == "help" else 2
    setup()
    if job == "demo":
        # --figures: the demo's report shows its pictures (a run draws none unless asked)
        run(BIN / "skysweep", "run", "scenarios/demo.yaml", "-o", "runs/demo", "--figures")
    elif job == "test":
        run(BIN / "ruff", "check", ".")
        run(BIN / "ruff", "format", "--check", ".")
        # the test job is CI's: hypothesis derandomized (tests/conftest.py's "ci" profile), so
        # a red run is reproducible and a green one is not luck; `pytest` alone explores
        os.environ.setdefault("CI", "1")
        run(PY, "-m", "pytest", "-n", "2", "-q", *argv[1:])
    elif job == "bench":
        for b in sorted((ROOT / "benchmarks").glob("*_bench.py")):
            run(PY, b)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
