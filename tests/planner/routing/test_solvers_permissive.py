"""The permissive GTSP backend (OR-tools routing, planner.routing.solvers.ortools): exact on small
instances against Held-Karp, never worse than back-and-forth, reproducible, and picked by "auto"
when elkai (LKH-3) is not installed."""

import importlib.util
import sys

import numpy as np
import pytest

import planner.routing.solvers as solvers
from planner.routing.gtsp import GtspProblem, back_and_forth, check_tour, held_karp, tour_cost
from planner.routing.solvers import SolverUnavailable, get_solver
from planner.routing.solvers import ortools as ors


def random_problem(rng, k, home=False, symmetric=False):
    """k two-node clusters (2i, 2i + 1), then optionally a home; asymmetric costs."""
    n = 2 * k + (1 if home else 0)
    pts = rng.uniform(0, 100, (n, 2))
    c = np.linalg.norm(pts[:, None] - pts[None], axis=2) + rng.uniform(0, 30, (n, n))
    if symmetric:
        rev = np.arange(n) ^ 1
        if home:
            rev[-1] = n - 1
        c = 0.5 * (c + c[rev][:, rev].T)  # cost[u, v] == cost[rev v, rev u], as Dubins
    clusters = [(2 * i, 2 * i + 1) for i in range(k)] + ([(2 * k,)] if home else [])
    return GtspProblem(c, tuple(clusters))


def lane_problem(k, rng):
    """Parallel lanes 10 apart, turns as distance plus a heading-reversal penalty."""
    p1 = np.column_stack([np.zeros(k), 10.0 * np.arange(k)])
    p2 = p1 + np.array([200.0, 0.0])
    entry = np.empty((2 * k, 2))
    exit_ = np.empty((2 * k, 2))
    entry[0::2], exit_[0::2] = p1, p2
    entry[1::2], exit_[1::2] = p2, p1
    d = np.linalg.norm(exit_[:, None] - entry[None], axis=2)
    same_way = (np.arange(2 * k)[:, None] % 2) == (np.arange(2 * k)[None, :] % 2)
    c = d + np.where(same_way, 300.0, 40.0) + rng.uniform(0, 5, (2 * k, 2 * k))
    return GtspProblem(c, tuple((2 * i, 2 * i + 1) for i in range(k)))


@pytest.mark.parametrize("seed", range(10))
def test_ortools_equals_held_karp(seed):
    rng = np.random.default_rng(100 + seed)
    k = 3 + seed % 6  # 3..8 clusters
    p = random_problem(rng, k, home=bool(seed % 2), symmetric=seed % 3 == 0)
    tour = ors.solve(p, runs=5, seed=1, time_limit_s=10.0)
    check_tour(p, tour)
    _, best = held_karp(p)
    assert tour_cost(p, tour) == pytest.approx(best, rel=1e-9, abs=1e-6)


def test_tour_starts_at_home_and_visits_every_cluster():
    p = random_problem(np.random.default_rng(3), 6, home=True)
    tour = ors.solve(p, runs=1, seed=4, time_limit_s=10.0)
    assert tour[0] == 12
    check_tour(p, tour)


@pytest.mark.parametrize("seed", range(4))
def test_never_longer_than_back_and_forth(seed):
    rng = np.random.default_rng(200 + seed)
    k = 25
    p = lane_problem(k, rng) if seed % 2 else random_problem(rng, k, symmetric=True)
    _, bf = back_and_forth(p, k)
    tour = ors.solve(p, runs=1, seed=seed, time_limit_s=10.0)
    check_tour(p, tour)
    assert tour_cost(p, tour) <= bf + 1e-9


def test_deterministic_same_seed_same_tour():
    rng = np.random.default_rng(11)
    p = random_problem(rng, 40, symmetric=True)
    a = ors.solve(p, runs=3, seed=7, time_limit_s=20.0)
    b = ors.solve(p, runs=3, seed=7, time_limit_s=20.0)
    assert a == b
    q = random_problem(rng, 12, home=True)
    assert ors.solve(q, runs=2, seed=3, time_limit_s=20.0) == ors.solve(
        q, runs=2, seed=3, time_limit_s=20.0
    )


def test_reversal_symmetry_detected():
    rng = np.random.default_rng(5)
    assert ors.reversal_symmetric(random_problem(rng, 6, symmetric=True))
    assert not ors.reversal_symmetric(random_problem(rng, 6))


def test_search_bound_shrinks_with_size_and_rejects_bad_input():
    small = ors.search_bound(random_problem(np.random.default_rng(0), 8), 5, 3.0)
    big = ors.search_bound(GtspProblem(np.ones((478, 478)), ((0, 1),)), 5, 3.0)
    assert small.searches == 5 and small.gls_solution_limit > 100
    assert big.searches == 1 and big.gls_solution_limit == 0
    with pytest.raises(ValueError, match="runs"):
        ors.search_bound(random_problem(np.random.default_rng(0), 3), 0, 3.0)
    with pytest.raises(ValueError, match="time_limit_s"):
        ors.search_bound(random_problem(np.random.default_rng(0), 3), 1, 0.0)


def test_non_finite_cost_between_clusters_rejected():
    p = random_problem(np.random.default_rng(1), 4)
    c = p.cost.copy()
    c[0, 3] = np.inf
    with pytest.raises(ValueError, match="finite"):
        ors.solve(GtspProblem(c, p.clusters))


def test_registry_lists_and_resolves_ortools():
    assert "ortools" in solvers.available()
    name, fn = get_solver("ortools")
    assert name == "ortools" and fn is ors.solve


@pytest.fixture
def no_elkai(monkeypatch):
    real = importlib.util.find_spec

    def find_spec(name, *args, **kwargs):
        if name == "elkai" or name.startswith("elkai."):
            return None
        return real(name, *args, **kwargs)

    monkeypatch.setattr(importlib.util, "find_spec", find_spec)
    monkeypatch.setattr(solvers, "find_spec", find_spec)
    monkeypatch.setitem(sys.modules, "elkai", None)  # `import elkai` now raises ImportError
    with pytest.raises(ImportError):
        import elkai  # noqa: F401


def test_auto_picks_ortools_without_elkai(no_elkai):
    assert solvers.available() == ["ortools"]
    name, fn = get_solver("auto")
    assert name == "ortools" and fn is ors.solve


def test_lkh_without_elkai_says_how_to_install(no_elkai):
    with pytest.raises(SolverUnavailable) as err:
        get_solver("lkh")
    msg = str(err.value)
    assert "\n" not in msg
    assert "pip install 'skysweep[lkh]'" in msg
    assert "non-commercial" in msg


def test_auto_prefers_lkh_when_elkai_is_installed():
    if importlib.util.find_spec("elkai") is None:
        pytest.skip("elkai not installed")
    assert get_solver("auto")[0] == "lkh"
