#!/usr/bin/env python3
"""Record the fingerprints that a behaviour-preserving change must leave unchanged.

    .venv/bin/python tools/fingerprints.py OUT.json [--jobs 2]
    .venv/bin/python tools/fingerprints.py --compare BEFORE.json AFTER.json

It drives the installed `skysweep` command only (never the library), so the same script
measures the code before and after a restructuring:

- the sha256 of `plan.json` for every scenario under `scenarios/` (sweep files, which have a
  `base:` and `parameters:`, are skipped: their variants are scenarios built from a base);
- the sha256 of the demo's `plan.json`, of its `flight.mcap`'s whole content less the
  `git_revision` metadata (the commit that wrote it) and of its `metrics.json` less the
  wall-clock `timings_s`, from `skysweep run`;
- the exit code of `skysweep check scenarios/regression`;
- the number of tests pytest collects.

`--compare` prints one line per fingerprint that differs and exits 1 if any does.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import hashlib
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BIN = ROOT / ".venv" / "bin"


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def mcap_digest(path: Path) -> str:
    """sha256 over everything an MCAP holds (header, schemas, channels, messages, attachments,
    metadata) but the `git_revision` metadata, which names the commit that wrote the file and so
    differs between any two commits by design."""
    from mcap.reader import make_reader

    h = hashlib.sha256()
    with path.open("rb") as f:
        reader = make_reader(f)
        header = reader.get_header()
        h.update(f"{header.profile}|{header.library}".encode())
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            h.update(f"{schema.name}|{schema.encoding}|{channel.topic}|".encode())
            h.update(schema.data)
            h.update(f"{message.log_time}|{message.publish_time}|{message.sequence}|".encode())
            h.update(message.data)
        for att in reader.iter_attachments():
            h.update(f"{att.name}|{att.media_type}|{att.log_time}|".encode())
            h.update(att.data)
        for meta in reader.iter_metadata():
            items = {k: v for k, v in meta.metadata.items() if k != "git_revision"}
            h.update(f"{meta.name}|{json.dumps(items, sort_keys=True)}".encode())
    return h.hexdigest()


def is_sweep(path: Path) -> bool:
    head = path.read_text(encoding="utf-8", errors="replace")
    keys = {line.split(":", 1)[0] for line in head.splitlines() if line and line[0].isalpha()}
    return "parameters" in keys and "base" in keys


def scenarios() -> list[Path]:
    return sorted(p for p in (ROOT / "scenarios").rglob("*.yaml") if not is_sweep(p))


def plan_one(scn: Path, tmp: Path) -> tuple[str, str]:
    rel = scn.relative_to(ROOT).as_posix()
    out = tmp / rel.replace("/", "__")
    cmd = [str(BIN / "skysweep"), "plan", str(scn), "-o", str(out)]
    r = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    if r.returncode != 0:
        return rel, f"exit {r.returncode}: {r.stderr.strip().splitlines()[-1:]}"
    return rel, sha256(out / "plan.json")


def record(out_path: Path, jobs: int) -> None:
    result: dict[str, object] = {}
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        with concurrent.futures.ThreadPoolExecutor(jobs) as pool:
            plans = dict(pool.map(lambda s: plan_one(s, tmp), scenarios()))
        result["plan.json"] = plans
        demo = tmp / "demo"
        subprocess.run(
            [str(BIN / "skysweep"), "run", "scenarios/demo.yaml", "-o", str(demo), "--quiet"],
            cwd=ROOT,
            check=True,
            capture_output=True,
        )
        result["demo"] = {"plan.json": sha256(demo / "plan.json")}
        result["demo"]["flight.mcap (less git_revision)"] = mcap_digest(demo / "flight.mcap")
        # metrics.json without its wall-clock timings, which differ from run to run
        metrics = json.loads((demo / "metrics.json").read_text())
        metrics.pop("timings_s", None)
        text = json.dumps(metrics, sort_keys=True).encode()
        result["demo"]["metrics.json (less timings_s)"] = hashlib.sha256(text).hexdigest()
    check = subprocess.run(
        [str(BIN / "skysweep"), "check", "scenarios/regression"], cwd=ROOT, capture_output=True
    )
    result["check_exit"] = check.returncode
    env = dict(os.environ)
    collected = subprocess.run(
        [str(BIN / "python"), "-m", "pytest", "--collect-only", "-q"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env=env,
    )
    last = [ln for ln in collected.stdout.splitlines() if "collected" in ln or "tests" in ln]
    result["tests"] = last[-1] if last else collected.stdout.strip().splitlines()[-1:]
    out_path.write_text(json.dumps(result, indent=1, sort_keys=True) + "\n")
    print(f"wrote {out_path}: {len(plans)} plans, tests: {result['tests']}")


def compare(before: Path, after: Path) -> int:
    a = json.loads(before.read_text())
    b = json.loads(after.read_text())
    diffs = []
    for name in sorted(set(a["plan.json"]) | set(b["plan.json"])):
        if a["plan.json"].get(name) != b["plan.json"].get(name):
            diffs.append(f"plan.json of {name} differs")
    for name in sorted(set(a["demo"]) | set(b["demo"])):
        if a["demo"].get(name) != b["demo"].get(name):
            diffs.append(f"demo {name} differs")
    if a["check_exit"] != b["check_exit"]:
        diffs.append(f"check exit {a['check_exit']} -> {b['check_exit']}")
    print(f"tests: {a['tests']} -> {b['tests']}")
    for line in diffs:
        print(line)
    n = len(a["plan.json"])
    print(f"{n} scenario plans, demo flight, check: {len(diffs)} difference(s)")
    return 1 if diffs else 0


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("out", nargs="?", type=Path, help="where to write the fingerprints (JSON)")
    ap.add_argument("--jobs", type=int, default=2, help="plans made at once (default 2)")
    ap.add_argument("--compare", nargs=2, type=Path, metavar=("BEFORE", "AFTER"))
    args = ap.parse_args(argv)
    if args.compare:
        return compare(*args.compare)
    if args.out is None:
        ap.error("give OUT.json or --compare BEFORE AFTER")
    record(args.out, args.jobs)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
