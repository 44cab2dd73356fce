"""Local search on GTSP tours of coverage segments: 2-opt and or-opt with orientation flips, and
the best node of every cluster for a fixed order.

A move reverses a stretch of the tour (2-opt, Croes 1958) or moves a block of one to three
clusters elsewhere, as it is or reversed (or-opt, Or 1976). A stretch flown backwards visits
every cluster by its other node (the segment flown the other way: `GtspProblem` clusters of two
nodes, thesis eq. 3.3-3.4), so a reversed stretch a_i .. a_j becomes rev(a_j) .. rev(a_i). Costs
are asymmetric (Dubins lengths, and more so in wind), so the stretch's own cost is recomputed
from prefix sums of the flipped arcs: every move's gain is exact, evaluated for all positions
at once (numpy, O(k^2) per pass for k clusters), and the best is applied until none gains.

`best_nodes_for_order` is the cluster optimisation of Fischetti, Salazar Gonzalez and Toth 1997
("A branch-and-cut algorithm for the symmetric generalized traveling salesman problem", sec. 5):
for a fixed cyclic order of clusters the cheapest choice of nodes is a shortest path through
the layers of their nodes.

`iterated_improve` repeats the local search from kicked copies of the best tour (iterated
local search, Lourenco, Martin and Stutzle 2003), a fixed number of kicks drawn from a seed.

Used by `planner.tour.solve` on every backend's tour: never costlier than its input.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from planner.routing.gtsp import GtspProblem, rotate_to_start, tour_cost

# Gains below this (in cost units: metres) are rounding, not improvements.
_GAIN_EPS = 1e-7
# Passes of the move search at most, per cluster of the tour.
_MAX_PASSES_PER_CLUSTER = 4
# Longest block that or-opt moves.
_MAX_BLOCK = 3
# Kicks of the iterated local search: ceil(_KICK_WORK / k^2), at most _MAX_KICKS.
_KICK_WORK = 320_000
_MAX_KICKS = 40


def partner_nodes(problem: GtspProblem) -> np.ndarray:
    """The other node of each two-node cluster; the node itself in a one-node cluster."""
    out = np.arange(problem.n_nodes)
    for nodes in problem.clusters:
        if len(nodes) == 2:
            out[nodes[0]], out[nodes[1]] = nodes[1], nodes[0]
    return out


def best_nodes_for_order(
    problem: GtspProblem, tour: tuple[int, ...] | list[int]
) -> tuple[tuple[int, ...], float]:
    """The tour's cluster order with the cheapest node of every cluster (see module doc);
    returns the tour (rotated by `rotate_to_start`) and its cost."""
    cl = problem.cluster_of()
    layers = [np.asarray(problem.clusters[int(cl[v])], dtype=np.int64) for v in tour]
    c = problem.cost
    best: tuple[tuple[int, ...], float] = (tuple(int(v) for v in tour), tour_cost(problem, tour))
    if len(layers) < 2:
        return best
    # the costs between consecutive layers, gathered once for every start node
    blocks = [c[a[:, None], b[None, :]] for a, b in itertools.pairwise(layers[1:])]
    for s in layers[0]:
        acc = c[s, layers[1]].astype(float)
        back = []
        for block in blocks:
            step = acc[:, None] + block
            back.append(np.argmin(step, axis=0))
            acc = step.min(axis=0)
        total = acc + c[layers[-1], s]
        j = int(np.argmin(total))
        if float(total[j]) < best[1] - _GAIN_EPS:
            cost = float(total[j])
            seq = [int(layers[-1][j])]
            for k in range(len(back) - 1, -1, -1):
                j = int(back[k][j])
                seq.append(int(layers[k + 1][j]))
            best = ((int(s), *reversed(seq)), cost)
    return rotate_to_start(best[0], problem), tour_cost(problem, best[0])


def _tour_context(c: np.ndarray, t: np.ndarray, r: np.ndarray) -> dict[str, np.ndarray]:
    """What every move of one pass of the search reads, gathered once: the arcs of the tour
    twice round (`fwd`, and `back` flown reversed) and their prefix sums, and the costs
    between the tour's positions, each tiled 2 x 2 so that a cyclic shift is a view:
    P[i, j] = c[t_i, t_j], AT[i, j] = c[t_j, r(t_i)] (into position i flown reversed) and
    B[i, j] = c[r(t_i), t_j] (out of position i flown reversed). The same numbers as
    indexing c pair by pair."""
    t2 = np.concatenate([t, t])
    fwd = c[t2[:-1], t2[1:]]
    back = c[r[t2[1:]], r[t2[:-1]]]
    rt = r[t]
    return {
        "t2": t2,
        "fwd": fwd,
        "back": back,
        "pf": np.concatenate([[0.0], np.cumsum(fwd)]),
        "pb": np.concatenate([[0.0], np.cumsum(back)]),
        "P": np.tile(c[t[:, None], t[None, :]], (2, 2)),
        "AT": np.tile(c[t[None, :], rt[:, None]], (2, 2)),
        "B": np.tile(c[rt[:, None], t[None, :]], (2, 2)),
    }


def _best_two_opt(c: np.ndarray, t: np.ndarray, r: np.ndarray, ctx) -> tuple[float, int, int]:
    """Best 2-opt move: reverse (and flip) positions i+1 .. j; (gain, i, j). `ctx`: the
    `_tour_context` of t."""
    k = len(t)
    fwd = ctx["fwd"][:k]  # arc k -> k+1
    back = ctx["back"][:k]  # the same arc flown reversed
    pf = np.concatenate([[0.0], np.cumsum(fwd)])
    pb = np.concatenate([[0.0], np.cumsum(back)])
    i = np.arange(k)[:, None]
    j = np.arange(k)[None, :]
    valid = (j > i + 1) & (j - i < k - 1)
    inner = (pb[j] - pb[i + 1]) - (pf[j] - pf[i + 1])  # arcs i+1 .. j-1, reversed minus forward
    # c[a, b] + c[e, f] - c[a, r[e]] - c[r[b], f] for a, b = t_i, t_i+1 and e, f = t_j, t_j+1
    a_re = ctx["AT"][:k, :k].T
    rb_f = ctx["B"][1 : k + 1, 1 : k + 1]
    gain = fwd[:, None] + fwd[None, :] - a_re - rb_f - inner
    gain = np.where(valid, gain, -np.inf)
    idx = int(np.argmax(gain))
    return float(gain.flat[idx]), idx // k, idx % k


def _best_or_opt(c: np.ndarray, t: np.ndarray, r: np.ndarray, length: int, ctx):
    """Best move of the block at positions s .. s+length-1 to between positions p, p+1, as it
    is or reversed; (gain, s, p, reversed). `ctx`: the `_tour_context` of t."""
    k = len(t)
    if k < length + 3:
        return -np.inf, 0, 0, False
    t2, pf, pb = ctx["t2"], ctx["pf"], ctx["pb"]
    s = np.arange(k)[:, None]
    p = np.arange(k)[None, :]
    first, last = t[s], t2[s + length - 1]
    before, after = t[(s - 1) % k], t2[s + length]
    inner_f = pf[s + length - 1] - pf[s]
    inner_b = pb[s + length - 1] - pb[s]
    removed = c[before, first] + c[last, after] - c[before, after]
    # p must lie outside the block and not be the position just before it
    off = (p - s) % k
    valid = (off >= length) & (off != k - 1)
    xy = ctx["fwd"][None, :k]  # c[x, y] for x, y = t_p, t_p+1
    a = length - 1
    # c[x, first] = P[p, s]; c[last, y] = P[s + length - 1, p + 1]
    keep = removed - (ctx["P"][:k, :k].T + ctx["P"][a : a + k, 1 : k + 1] - xy)
    # c[x, r[last]] = AT[s + length - 1, p]; c[r[first], y] = B[s, p + 1]
    flip = removed + inner_f - inner_b - (ctx["AT"][a : a + k, :k] + ctx["B"][:k, 1 : k + 1] - xy)
    out = []
    for g, rev in ((keep, False), (flip, True)):
        g = np.where(valid, g, -np.inf)
        idx = int(np.argmax(g))
        out.append((float(g.flat[idx]), idx // k, idx % k, rev))
    return max(out, key=lambda o: o[0])


def _apply_or_opt(t: list[int], r: np.ndarray, s: int, p: int, length: int, rev: bool):
    k = len(t)
    block = [t[(s + m) % k] for m in range(length)]
    if rev:
        block = [int(r[v]) for v in reversed(block)]
    anchor = t[p]
    rest = [t[(s + length + m) % k] for m in range(k - length)]
    at = rest.index(anchor)
    return rest[: at + 1] + block + rest[at + 1 :]


def improve_tour(
    problem: GtspProblem, tour: tuple[int, ...] | list[int]
) -> tuple[tuple[int, ...], float]:
    """2-opt and or-opt (blocks of 1 to 3) with flips, best move first, then the best nodes for
    the order; never costlier than `tour`. Returns the tour (rotated) and its cost."""
    c = np.asarray(problem.cost, dtype=float)
    r = partner_nodes(problem)
    t = [int(v) for v in tour]
    if len(t) >= 4:
        for _ in range(_MAX_PASSES_PER_CLUSTER * len(t)):
            arr = np.asarray(t, dtype=np.int64)
            ctx = _tour_context(c, arr, r)
            g2, i, j = _best_two_opt(c, arr, r, ctx)
            moves = [(g2, "2opt", (i, j))]
            for length in range(1, min(_MAX_BLOCK, len(t) - 3) + 1):
                g, s, p, rev = _best_or_opt(c, arr, r, length, ctx)
                moves.append((g, "or", (s, p, length, rev)))
            gain, kind, args = max(moves, key=lambda m: m[0])
            if not gain > _GAIN_EPS:
                break
            if kind == "2opt":
                i, j = args
                t = t[: i + 1] + [int(r[v]) for v in reversed(t[i + 1 : j + 1])] + t[j + 1 :]
            else:
                t = _apply_or_opt(t, r, *args)
    return best_nodes_for_order(problem, t)


def kicks_for(n_clusters: int) -> int:
    """How many kicks `iterated_improve` makes by default: about constant work (one local search
    scans O(k^2) moves), at most _MAX_KICKS."""
    return max(1, min(_MAX_KICKS, math.ceil(_KICK_WORK / max(n_clusters, 1) ** 2)))


def iterated_improve(
    problem: GtspProblem, tour: tuple[int, ...] | list[int], kicks: int, seed: int
) -> tuple[tuple[int, ...], float]:
    """Iterated local search (Lourenco, Martin and Stutzle 2003): from the best tour so far, a
    kick (one stretch reversed and flipped, another moved; both drawn from `seed`) and
    `improve_tour`; a cheaper result is kept. Deterministic for a seed; never costlier than
    `tour`."""
    best_t, best_c = improve_tour(problem, tour)
    k = len(best_t)
    if k < 5:
        return best_t, best_c
    rng = np.random.default_rng(int(seed))
    r = partner_nodes(problem)
    for _ in range(int(kicks)):
        t = list(best_t)
        i, j = sorted(int(x) for x in rng.choice(np.arange(1, k), 2, replace=False))
        t = t[:i] + [int(r[v]) for v in reversed(t[i:j])] + t[j:]
        i, j = sorted(int(x) for x in rng.choice(np.arange(1, k), 2, replace=False))
        t = t[:i] + t[j:] + t[i:j]
        cand_t, cand_c = improve_tour(problem, t)
        if cand_c < best_c - _GAIN_EPS:
            best_t, best_c = cand_t, cand_c
    return best_t, best_c
