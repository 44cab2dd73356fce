#!/usr/bin/env python3
"""Record the fingerprints that a behaviour-preserving change must leave unchanged.

    .venv/bin/python tools/fingerprints.py OUT.json [--jobs 2]
    .venv/bin/python tools/fingerprints.py --compare BEFORE.json AFTER.json

It drives the installed `skysweep` command only (never the library), so the same script
measures the code before and after a restructuring:

- the sha256 of `plan.json` for every scenario under `scenarios/` (sweep files, which have a
  `base:` and `parameters:`, are skipped: their variants are scenarios built from a base), of
  the same JSON less `scenario_sha256`, and of the scenario's YAML data, so that a scenario
  whose comments changed is told apart from a plan that changed;
- the sha256 of the demo's `plan.json`, of its `flight.mcap`'s whole content less the
  `git_revision` metadata (the commit that wrote it) and of its `metrics.json` less the
  wall-clock `timings_s`, from `skysweep run`;
- the exit code of `skysweep check scenarios/regression`;
- the number of tests pytest collects.

`--compare` prints one line per fingerprint that differs and exits 1 if any does (a plan that
differs only in the hash of a scenario whose data is the same is listed, not counted).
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


def plan_one(scn: Path, tmp: Path) -> tuple[str, dict[str, str]]:
    """The plan's sha256, the sha256 of its JSON less `scenario_sha256` (the hash of the
    scenario's text, which a comment changes), and the sha256 of the scenario's YAML data."""
    import yaml

    rel = scn.relative_to(ROOT).as_posix()
    out = tmp / rel.replace("/", "__")
    cmd = [str(BIN / "skysweep"), "plan", str(scn), "-o", str(out)]
    r = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    data = json.dumps(yaml.safe_load(scn.read_text(encoding="utf-8")), sort_keys=True)
    fp = {"scenario data": hashlib.sha256(data.encode()).hexdigest()}
    if r.returncode != 0:
        fp["plan.json"] = f"exit {r.returncode}: {r.stderr.strip().splitlines()[-1:]}"
        return rel, fp
    fp["plan.json"] = sha256(out / "plan.json")
    doc = json.loads((out / "plan.json").read_text())
    doc.pop("scenario_sha256", None)
    text = json.dumps(doc, sort_keys=True).encode()
    fp["plan.json less scenario_sha256"] = hashlib.sha256(text).hexdigest()
    return rel, fp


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
    notes = []
    for name in sorted(set(a["plan.json"]) | set(b["plan.json"])):
        pa, pb = a["plan.json"].get(name), b["plan.json"].get(name)
        if not isinstance(pa, dict) or not isinstance(pb, dict):  # an older record: bare sha
            if (pa.get("plan.json") if isinstance(pa, dict) else pa) != (
                pb.get("plan.json") if isinstance(pb, dict) else pb
            ):
                diffs.append(f"plan.json of {name} differs")
            continue
        if pa["plan.json"] == pb["plan.json"]:
            continue
        content = "plan.json less scenario_sha256"
        if pa.get(content) == pb.get(content) and pa["scenario data"] == pb["scenario data"]:
            notes.append(
                f"plan.json of {name} differs only in scenario_sha256: the scenario's text "
                "changed, its data did not (a comment)"
            )
        else:
            diffs.append(f"plan.json of {name} differs")
    for name in sorted(set(a["demo"]) | set(b["demo"])):
        if a["demo"].get(name) != b["demo"].get(name):
            diffs.append(f"demo {name} differs")
    if a["check_exit"] != b["check_exit"]:
        diffs.append(f"check exit {a['check_exit']} -> {b['check_exit']}")
    print(f"tests: {a['tests']} -> {b['tests']}")
    for line in notes + diffs:
        print(line)
    n = len(a["plan.json"])
    print(
        f"{n} scenario plans, demo flight, check: {len(diffs)} difference(s)"
        + (f", {len(notes)} in the scenario's own text hash only" if notes else "")
    )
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
