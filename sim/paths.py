"""Where the project's own folders are: the repository root and the aircraft models' root.

One place for both, so that a module's depth in the package tree never decides where it looks
(`aircraft/<model>/` holds each model's JSBSim XML and its limits.yaml).
"""

from __future__ import annotations

from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
AIRCRAFT_ROOT = REPO_ROOT / "aircraft"
