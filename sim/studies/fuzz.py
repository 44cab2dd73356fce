"""Property-based fuzzing (hypothesis) of the scenario loader, the geometry and the planner.

Properties (each a function of one generated example that returns an outcome label, or raises
when the property is broken):

- `loader_text`: random YAML-ish text -> `sim.scenario.parse_scenario` gives a `Scenario` or a
  one-line `ScenarioError`; nothing else (no other exception, no traceback for the user).
- `loader_mutation`: random mutations of a valid scenario (a key deleted, renamed or misspelt, a
  value replaced by a number, NaN, infinity, a string, a list, null...; characters inserted,
  deleted, lines duplicated) -> the same property.
- `segments`: `planner.geometry.segments.make_segments` on random convex polygons: every segment
lies in
  the field and along the sweep direction, neighbours are no more than a swath apart, and the
  strips of half a swath either side of the segments reach both support lines of the field
  (thesis eq. 3.2-3.4).
- `dubins`: `planner.curves.dubins.shortest_path` between random poses ends at the target pose, is
no
  shorter than the straight line and no longer than it plus 4 pi r (a loose bound: any pose is
  reachable with two full turns), and passes the independent check (`sim.evaluate.plan_check`):
  continuity and curvature <= 1/r (Dubins 1957).
- `planner`: `planner.plan.plan` on random convex fields with random obstacles around them
  passes `sim.evaluate.plan_check.check_plan` (continuity, curvature, climb/dive, clearance), or
  refuses
  with a `PlanningError`.

Profiles: the test suite runs a small one (tests/sim/studies/test_fuzz_reliability.py);
``.venv/bin/python -m sim.studies.fuzz --long`` runs >= 10,000 examples of each property and
writes the last
result
to reports/fuzz.md (counts of outcomes, failures with their falsifying example, timings).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import seed as hyp_seed
from hypothesis import strategies as st
from shapely.geometry import MultiPoint, Point, Polygon, box

from planner.curves import dubins
from planner.geometry.segments import make_segments
from planner.mission import Airframe, Mission, Obstacle, PlannerOptions
from planner.plan import plan
from planner.result import PlanningError
from sim.errors import ScenarioError
from sim.evaluate.plan_check import check_plan, check_trajectory
from sim.paths import REPO_ROOT
from sim.scenario import Scenario, parse_scenario, strict_yaml

REPO = REPO_ROOT

# A valid scenario with every section, the seed of the mutations.
VALID_SCENARIO = """\
name: fuzz
seed: 3
aircraft:
  model: x8
  turn_radius_m: 40
  max_climb_deg: 30
  max_dive_deg: 30
area:
  polygon: [[0, 0], [300, 0], [300, 140], [0, 140]]
coverage_altitude_m: 20
camera:
  fov_deg: 73.74
  side_overlap: 0.1
  trigger_interval_s: 0.5
planner:
  direction: auto
  solver: auto
  runs: 2
  home: [-100, -100]
  run_in_m: 10
obstacles:
  - name: trees
    polygon: [[-35, -60], [-5, -60], [-5, 200], [-35, 200]]
    height_m: 20
clearance:
  horizontal_m: 5
  vertical_m: 5
wind:
  speed_mps: 3
  from_deg: 90
  turbulence: light
sim:
  rate_hz: 120
  guidance_rate_hz: 60
evaluation:
  resolution_m: 0.5
origin:
  lat_deg: 50
  lon_deg: 14
faults:
  gps: {noise_m: 2, correlation_s: 1}
  airspeed: {bias_mps: -1}
  gust: {at_s: 10, duration_s: 2, speed_mps: 4}
  motor: {fails_at_s: 100}
expect:
  min_flown_coverage: 0.9
"""

_YAMLISH = st.lists(
    st.sampled_from(
        [
            *"abcdemnoprstuwxyz_019.-+eE:,[]{}#&*!|>'\"% \n\t\\",
            *("\n  ", ": ", "- ", "nan", ".inf", "null", "true", "polygon", "aircraft", "area"),
            *("\x00", "\x85", "\ufeff", "\u2028", "\udcff", "\n  polygon: [[0, 0], [1, 1]]"),
            *("aircraft: {turn_radius_m: 40}\n", "camera:\n  swath_m: 30\n", "&a ", "*a", "!!"),
        ]
    ),
    max_size=120,
).map("".join)

_VALUES = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(10**12), max_value=10**12),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=20),
    st.lists(st.floats(min_value=-1e6, max_value=1e6), max_size=4),
    st.lists(st.lists(st.integers(-1000, 1000), min_size=0, max_size=3), max_size=6),
    st.dictionaries(st.text(max_size=8), st.integers(), max_size=3),
)


@st.composite
def _mutated_scenario(draw: st.DrawFn) -> str:
    doc: Any = strict_yaml.safe_load(VALID_SCENARIO)
    n_ops = draw(st.integers(1, 3))
    for _ in range(n_ops):
        # walk to a random mapping (or list) inside the document
        node = doc
        path: list[Any] = []
        for _depth in range(draw(st.integers(0, 3))):
            if isinstance(node, dict) and node:
                k = draw(st.sampled_from(sorted(node, key=str)))
            elif isinstance(node, list) and node:
                k = draw(st.integers(0, len(node) - 1))
            else:
                break
            if not isinstance(node[k], dict | list):
                break
            path.append(k)
            node = node[k]
        op = draw(st.sampled_from(["delete", "replace", "add", "rename"]))
        if isinstance(node, dict) and node:
            key = draw(st.sampled_from(sorted(node, key=str)))
            if op == "delete":
                del node[key]
            elif op == "replace":
                node[key] = draw(_VALUES)
            elif op == "add":
                node[draw(st.text(min_size=1, max_size=12))] = draw(_VALUES)
            else:
                new = str(key)
                i = draw(st.integers(0, max(len(new) - 1, 0)))
                new = new[:i] + draw(st.sampled_from(["", "x", "_", "s"])) + new[i + 1 :]
                node[new] = node.pop(key)
        elif isinstance(node, list) and node:
            i = draw(st.integers(0, len(node) - 1))
            if op == "delete":
                del node[i]
            else:
                node[i] = draw(_VALUES)
    text = strict_yaml.safe_dump(doc, sort_keys=False, allow_unicode=True)
    # text-level damage, sometimes
    kind = draw(st.sampled_from(["none", "none", "insert", "delete", "dup_line"]))
    if kind == "insert" and text:
        i = draw(st.integers(0, len(text)))
        text = text[:i] + draw(st.text(max_size=5)) + text[i:]
    elif kind == "delete" and text:
        i = draw(st.integers(0, len(text) - 1))
        text = text[:i] + text[i + draw(st.integers(1, 10)) :]
    elif kind == "dup_line":
        lines = text.splitlines(keepends=True)
        i = draw(st.integers(0, len(lines) - 1))
        text = "".join(lines[: i + 1] + lines[i:])
    return text


def _loader_property(text: str) -> str:
    try:
        scn = parse_scenario(text, source="fuzz.yaml")
    except ScenarioError as e:
        msg = str(e)
        if "\n" in msg or not msg.startswith("fuzz.yaml"):
            raise AssertionError(f"bad message {msg!r}") from None
        return "ScenarioError"
    if not isinstance(scn, Scenario):
        raise AssertionError(f"parse_scenario returned {type(scn)}")
    return "valid Scenario"


def loader_text(text: str) -> str:
    return _loader_property(text)


def loader_mutation(text: str) -> str:
    return _loader_property(text)


@st.composite
def _convex_polygon(draw: st.DrawFn, min_size_m: float = 40.0, max_size_m: float = 300.0):
    n = draw(st.integers(3, 9))
    size = draw(st.floats(min_size_m, max_size_m))
    pts = draw(
        st.lists(
            st.tuples(st.floats(0.0, 1.0), st.floats(0.0, 1.0)), min_size=n, max_size=n, unique=True
        )
    )
    hull = MultiPoint([(x * size, y * size) for x, y in pts]).convex_hull
    if not isinstance(hull, Polygon) or hull.area < 0.05 * size * size:
        return None
    xy = np.asarray(hull.exterior.coords)[:-1]
    # drop near-duplicate vertices that would make the loader refuse the polygon
    keep = np.hypot(*(np.roll(xy, -1, axis=0) - xy).T) > 1e-3
    xy = xy[keep]
    if len(xy) < 3:
        return None
    return tuple((float(x), float(y)) for x, y in xy)


def _min_width(xy: tuple[tuple[float, float], ...]) -> float:
    a = np.asarray(xy)
    e = np.roll(a, -1, axis=0) - a
    best = math.inf
    for (ex, ey), p in zip(e, a, strict=True):
        nrm = np.array([-ey, ex]) / math.hypot(ex, ey)
        best = min(best, float(np.max((a - p) @ nrm) - np.min((a - p) @ nrm)))
    return best


@st.composite
def _segments_case(draw: st.DrawFn):
    poly = draw(_convex_polygon())
    yaw = draw(st.floats(-math.pi, math.pi))
    swath = draw(st.floats(2.0, 60.0))
    return poly, yaw, swath


def segments(case) -> str:
    poly, yaw, swath = case
    if poly is None:
        return "degenerate polygon (skipped)"
    xy = np.asarray(poly)
    seg = make_segments(xy, yaw, swath)
    field = Polygon(xy)
    d = np.array([math.cos(yaw), math.sin(yaw)])
    nrm = np.array([-d[1], d[0]])
    proj = xy @ nrm
    lo, hi = float(proj.min()), float(proj.max())
    if seg.n == 0:
        raise AssertionError("no segments")
    tol = 1e-6 * max(1.0, float(np.abs(xy).max()))
    for p in np.vstack([seg.p1_xy, seg.p2_xy]):
        if field.distance(Point(p)) > tol:
            raise AssertionError(f"segment end {p} outside the field")
    v = seg.p2_xy - seg.p1_xy
    lens = np.hypot(v[:, 0], v[:, 1])
    along = np.abs(v[lens > tol] @ d)  # the passes' yaw is taken modulo pi
    if np.any(along < lens[lens > tol] * (1 - 1e-9)):
        raise AssertionError("a segment is not along the sweep direction")
    off = np.sort(seg.p1_xy @ nrm)
    if np.any(np.diff(off) > swath + tol):
        raise AssertionError(f"neighbours {np.diff(off).max():.6g} m apart, swath {swath}")
    if off[0] - swath / 2 > lo + tol or off[-1] + swath / 2 < hi - tol:
        raise AssertionError("the swaths do not reach the field's support lines")
    return f"{'1' if seg.n == 1 else '2-9' if seg.n < 10 else '10+'} segments"


_POSE = st.tuples(st.floats(-500, 500), st.floats(-500, 500), st.floats(-2 * math.pi, 2 * math.pi))


@st.composite
def _dubins_case(draw: st.DrawFn):
    return draw(_POSE), draw(_POSE), draw(st.floats(1.0, 200.0))


def dubins_path(case) -> str:
    (x0, y0, h0), (x1, y1, h1), r = case
    p = dubins.shortest_path(x0, y0, h0, x1, y1, h1, r)
    d = math.hypot(x1 - x0, y1 - y0)
    if p.length_m < d - 1e-6 * max(1.0, d):
        raise AssertionError(f"length {p.length_m} shorter than the straight line {d}")
    if p.length_m > d + 4 * math.pi * r + 1e-6:
        raise AssertionError(f"length {p.length_m} longer than d + 4 pi r")
    if p.length_m <= 0.0:
        return "zero length"
    xe, ye, he = p.end_pose()
    tol = 1e-6 * max(1.0, r, d)
    if math.hypot(xe - x1, ye - y1) > tol:
        raise AssertionError(f"ends at ({xe}, {ye}), not ({x1}, {y1})")
    if abs(math.remainder(he - h1, 2 * math.pi)) > 1e-6:
        raise AssertionError(f"ends at heading {he}, not {h1}")
    traj = p.trajectory(z_m=10.0)
    chk = check_trajectory(
        traj, turn_radius_m=r, max_climb_rad=0.5, max_dive_rad=0.5, step_m=max(0.05, r / 50)
    )
    if not chk.ok:
        raise AssertionError("; ".join(chk.problems))
    return p.word


@st.composite
def _obstacle_near(draw: st.DrawFn, field: Polygon):
    """A random convex obstacle outside the field, within 60 m of it, or None."""
    x0, y0, x1, y1 = field.bounds
    side = draw(st.sampled_from(["w", "e", "s", "n"]))
    gap = draw(st.floats(0.0, 40.0))
    w = draw(st.floats(5.0, 60.0))
    ln = draw(st.floats(5.0, 400.0))
    c = draw(st.floats(-0.2, 1.2))
    if side in ("w", "e"):
        cy = y0 + c * (y1 - y0)
        xa = x0 - gap - w if side == "w" else x1 + gap
        poly = box(xa, cy - ln / 2, xa + w, cy + ln / 2)
    else:
        cx = x0 + c * (x1 - x0)
        ya = y0 - gap - w if side == "s" else y1 + gap
        poly = box(cx - ln / 2, ya, cx + ln / 2, ya + w)
    if field.intersection(poly).area > 0.0:
        return None
    h = draw(st.floats(3.0, 60.0))
    return Obstacle(tuple(poly.exterior.coords)[:-1], h, f"ob-{side}")


@st.composite
def _planner_case(draw: st.DrawFn):
    poly = draw(_convex_polygon(60.0, 300.0))
    if poly is None:
        return None
    field = Polygon(poly)
    width = _min_width(poly)
    swath = draw(st.floats(min(15.0, width), min(60.0, width)))
    obstacles = tuple(o for o in draw(st.lists(_obstacle_near(field), max_size=3)) if o is not None)
    r = draw(st.floats(15.0, 60.0))
    climb = math.radians(draw(st.floats(10.0, 35.0)))
    dive = math.radians(draw(st.floats(10.0, 35.0)))
    direction = draw(st.one_of(st.just("auto"), st.floats(0.0, math.pi)))
    home = draw(st.one_of(st.none(), st.tuples(st.floats(-150, -50), st.floats(-150, -50))))
    opts = PlannerOptions(
        direction=direction,
        solver="auto",
        runs=1,
        seed=draw(st.integers(0, 1000)),
        time_limit_s=1.0,
        home_xy=home,
        clearance_h_m=draw(st.floats(0.0, 15.0)),
        clearance_v_m=draw(st.floats(0.0, 15.0)),
        run_in_m=draw(st.sampled_from([0.0, 0.0, 10.0, 25.0])),
    )
    return Mission(
        field_xy=poly,
        airframe=Airframe(turn_radius_m=r, max_climb_rad=climb, max_dive_rad=dive),
        swath_m=swath,
        coverage_alt_m=draw(st.floats(10.0, 60.0)),
        obstacles=obstacles,
        options=opts,
    )


def planner_check(mission: Mission | None) -> str:
    if mission is None:
        return "degenerate field (skipped)"
    try:
        p = plan(mission)
    except PlanningError as e:
        return f"PlanningError: {str(e)[:60]}"
    except ValueError as e:
        # the loader would refuse these (validate_obstacles); the planner must say why
        if "\n" in str(e):
            raise AssertionError(f"multi-line ValueError {e!r}") from None
        return f"ValueError: {str(e)[:40]}"
    chk = check_plan(p)
    if not chk.ok:
        raise AssertionError("; ".join(chk.problems))
    lifted = any(m.lifted for m in p.maneuvers)
    return "plan passed the check" + (" (lifted)" if lifted else "")


@dataclass(frozen=True)
class Property:
    name: str
    func: Callable[[Any], str]
    strategy: st.SearchStrategy
    small: int
    long: int


PROPERTIES: tuple[Property, ...] = (
    Property("loader_text", loader_text, _YAMLISH, 200, 10_000),
    Property("loader_mutation", loader_mutation, _mutated_scenario(), 150, 10_000),
    Property("segments", segments, _segments_case(), 150, 10_000),
    Property("dubins", dubins_path, _dubins_case(), 150, 10_000),
    Property("planner", planner_check, _planner_case(), 25, 10_000),
)


@dataclass(frozen=True)
class FuzzResult:
    name: str
    max_examples: int
    calls: int
    outcomes: dict[str, int]
    failure: str | None
    seconds: float
    seed: int = 0
    notes: tuple[str, ...] = field(default_factory=tuple)


def _run_chunk(prop: Property, n: int, seed: int, counts: Counter[str]) -> str | None:
    def body(x: Any) -> None:
        counts[prop.func(x)] += 1

    test = settings(
        max_examples=n,
        deadline=None,
        database=None,
        suppress_health_check=list(HealthCheck),
        phases=(Phase.generate, Phase.shrink),
        print_blob=False,
    )(hyp_seed(seed)(given(prop.strategy)(body)))
    try:
        test()
    except Exception as e:  # a broken property: keep the falsifying example
        notes = getattr(e, "__notes__", [])
        failure = f"{type(e).__name__}: {e}".splitlines()[0][:300]
        if notes:
            failure += " | " + " ".join(n.strip() for n in notes)[:600]
        return failure
    return None


def run_property(
    prop: Property,
    max_examples: int,
    seed: int = 0,
    *,
    chunk: int = 1000,
    budget_s: float | None = None,
    on_chunk: Callable[[FuzzResult], None] | None = None,
) -> FuzzResult:
    """Run one property for `max_examples` generated examples; never raises.

    The examples are drawn in chunks of `chunk` (hypothesis seeded seed, seed + 1, ...), so a
    time budget (`budget_s`) can stop between chunks; `on_chunk` sees the result so far.
    """
    counts: Counter[str] = Counter()
    t0 = time.perf_counter()
    failure = None
    done = 0
    k = 0
    res = None
    while done < max_examples:
        n = min(chunk, max_examples - done)
        failure = _run_chunk(prop, n, seed + k, counts)
        done += n
        k += 1
        res = FuzzResult(
            name=prop.name,
            max_examples=done,
            calls=sum(counts.values()),
            outcomes=dict(counts.most_common()),
            failure=failure,
            seconds=time.perf_counter() - t0,
            seed=seed,
        )
        if on_chunk is not None:
            on_chunk(res)
        if failure is not None or (budget_s is not None and res.seconds > budget_s):
            break
    assert res is not None
    return res


def _outcome_summary(outcomes: dict[str, int], top: int = 6) -> str:
    # group the PlanningError / ValueError reasons
    grouped: Counter[str] = Counter()
    for k, v in outcomes.items():
        grouped[k] += v
    items = grouped.most_common()
    shown = [f"{k}: {v}" for k, v in items[:top]]
    if len(items) > top:
        shown.append(f"{len(items) - top} other outcomes: {sum(v for _, v in items[top:])}")
    return "; ".join(shown)


def fuzz_markdown(results: list[FuzzResult], profile: str) -> str:
    lines = [
        f"# Fuzzing ({profile} profile)",
        "",
        "Written by `.venv/bin/python -m sim.studies.fuzz"
        + (" --long" if profile == "long" else "")
        + "` "
        "(properties in `sim/studies/fuzz.py`, hypothesis, seeded). `calls` counts every example "
        "the "
        "property saw (generation and shrinking).",
        "",
        "| property | examples | calls | time (s) | result | outcomes |",
        "|---|---:|---:|---:|---|---|",
    ]
    for r in results:
        res = "passed" if r.failure is None else "**FAILED**"
        lines.append(
            f"| {r.name} | {r.max_examples} | {r.calls} | {r.seconds:.0f} | {res} | "
            f"{_outcome_summary(r.outcomes).replace('|', '/')} |"
        )
    fails = [r for r in results if r.failure]
    lines += ["", "## Findings", ""]
    if not fails:
        lines.append("No property failed.")
    for r in fails:
        lines.append(f"- `{r.name}`: {r.failure}")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    from sim.atomic import write_text

    ap = argparse.ArgumentParser(
        prog=".venv/bin/python -m sim.studies.fuzz", description=__doc__.splitlines()[0]
    )
    ap.add_argument("--long", action="store_true", help=">= 10,000 examples per property")
    ap.add_argument("--examples", type=int, default=None, help="examples per property")
    ap.add_argument("--only", action="append", help="run only this property (repeatable)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("-o", "--output", default=None, help="default reports/fuzz.md (--long)")
    ap.add_argument("--budget-s", type=float, default=None, help="time budget per property")
    args = ap.parse_args(argv)
    profile = "long" if args.long else "small"
    out = args.output or (str(REPO / "reports" / "fuzz.md") if args.long else None)
    results: list[FuzzResult] = []

    def save(partial: FuzzResult | None = None) -> None:
        # rewritten after every chunk: an interrupted or timed-out run leaves what it did
        if out:
            rows = results + ([partial] if partial is not None else [])
            write_text(out, fuzz_markdown(rows, profile))

    for prop in PROPERTIES:
        if args.only and prop.name not in args.only:
            continue
        n = args.examples or (prop.long if args.long else prop.small)
        r = run_property(prop, n, args.seed, budget_s=args.budget_s, on_chunk=save)
        print(
            f"{r.name}: {r.max_examples} examples, {r.calls} calls in {r.seconds:.1f} s, "
            f"{'passed' if r.failure is None else 'FAILED: ' + r.failure}",
            flush=True,
        )
        results.append(r)
        save()
    if out:
        print(f"wrote {out}")
    return 0 if all(r.failure is None for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
