"""What the docs, comments and docstrings name exists: modules, commands and files.

A move or a rename leaves references behind in prose that no import checks. This walks every
file git tracks (Markdown, YAML, TOML, Python, the message table) and checks three kinds of
reference:

- `python -m MODULE`: MODULE is a module of `planner` or `sim`;
- a dotted name under a package of ours (`planner.curves.lift.round_profile`,
  `sim.log.mcap.flight`): the module exists, and the attribute after it, if any, is a word of
  that module's source; a dotted name whose second part is neither a module of ours nor a key
  of that scenario section (`planner.wind`, `sim.rate_hz` are scenario keys) is a stale module;
- a path into the repository (`sim/flight/loop.py`, `benchmarks/plan_bench.py`,
  `docs/plan-json.md`): the file exists. Paths under a `runs/` folder are outputs, and a path
  followed by `:LINE` is quoted from an error message.

The tests are left out of the dotted check: they spell scenario keys wrong on purpose.
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SUFFIXES = {".py", ".md", ".yaml", ".yml", ".toml", ".tsv"}
DOTTED = re.compile(r"(?<![\w./-])((?:planner|sim)(?:\.[A-Za-z_][A-Za-z0-9_]*)+)")
PYTHON_M = re.compile(r"python3? -m ((?:planner|sim)[\w.]*)")
PATH = re.compile(
    r"(?<![\w./-])((?:planner|sim|benchmarks|tests|tools|docs|reports|scenarios|aircraft|"
    r"foxglove)/[\w./-]*\.(?:py|md|yaml|json|png|csv|tsv|xml|geojson|tif|mcap))(?![\w/]|:\d)"
)
FILE_SUFFIXES = (".py", ".yaml", ".md", ".json", ".png", ".csv")


def tracked_files() -> list[Path]:
    out = subprocess.run(
        ["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout.split()
    return [ROOT / f for f in out if Path(f).suffix in SUFFIXES and (ROOT / f).is_file()]


def our_modules() -> dict[str, Path]:
    mods = {}
    for tree in ("planner", "sim"):
        for path in (ROOT / tree).rglob("*.py"):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            mods[".".join(parts)] = path
    return mods


def scenario_keys() -> dict[str, set[str]]:
    """The keys of the scenario sections named like our packages (`planner:`, `sim:`)."""
    from sim.scenario import keys

    return {"planner": set(keys.PLANNER_KEYS), "sim": set(keys.SIM_KEYS)}


def dotted_problem(name: str, mods: dict[str, Path], section_keys: dict[str, set[str]]) -> str:
    parts = name.split(".")
    for i in range(len(parts), 0, -1):
        module = ".".join(parts[:i])
        if module in mods:
            if i == 1:
                known = parts[1] in section_keys[parts[0]]
                return "" if known else f"{name}: no module {parts[0]}.{parts[1]}"
            rest = parts[i:]
            if rest and not re.search(rf"\b{re.escape(rest[0])}\b", mods[module].read_text()):
                return f"{name}: {module} has no {rest[0]}"
            return ""
    return f"{name}: no such module"


def problems() -> list[str]:
    mods = our_modules()
    section_keys = scenario_keys()
    out = []
    for path in tracked_files():
        rel = path.relative_to(ROOT)
        if rel.parts[:2] == ("tests", "meta"):
            continue
        for no, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            at = f"{rel}:{no}"
            for m in PYTHON_M.finditer(line):
                if m.group(1).rstrip(".") not in mods:
                    out.append(f"{at}: python -m {m.group(1)}: no such module")
            for m in DOTTED.finditer(line) if rel.parts[0] != "tests" else ():
                name = m.group(1)
                if name.endswith(FILE_SUFFIXES):
                    continue
                problem = dotted_problem(name, mods, section_keys)
                if problem:
                    out.append(f"{at}: {problem}")
            for m in PATH.finditer(line):
                target = m.group(1)
                if "runs/" in target or not target:
                    continue
                if not (ROOT / target).exists():
                    out.append(f"{at}: {target}: no such file")
    return out


def test_every_module_command_and_file_the_docs_name_exists():
    assert problems() == []


def test_the_reference_check_finds_stale_names():
    mods = our_modules()
    keys = scenario_keys()
    assert dotted_problem("planner.curves.lift.round_profile", mods, keys) == ""
    assert dotted_problem("planner.wind", mods, keys) == ""  # a scenario key
    assert "no module planner.cells" in dotted_problem("planner.cells", mods, keys)
    assert "has no nothing_here" in dotted_problem("sim.flight.loop.nothing_here", mods, keys)
    assert "no module sim.thesis" in dotted_problem("sim.thesis.generate", mods, keys)
    assert PYTHON_M.findall("run python -m sim.studies.fuzz -o x") == ["sim.studies.fuzz"]
    text = "see `sim/flight/loop.py`, and scenarios/field.yaml:15: an error message"
    assert PATH.findall(text) == ["sim/flight/loop.py"]


if __name__ == "__main__":
    print("\n".join(problems()) or "no stale references")
