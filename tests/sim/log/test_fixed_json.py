"""Fixed-point JSON numbers written by numpy (sim.log.fixed_json) read back as the rounded
values, bit for bit; the flight map's features in that form are those of the dict form."""

from __future__ import annotations

import json

import numpy as np
import pytest

from sim.gis_export import (
    GisScene,
    Zone,
    flight_map_features_json,
    flight_map_geojson,
    path_feature,
    path_feature_json,
)
from sim.log.fixed_json import fixed_point_positions, round_half_even


def _rounded(v: np.ndarray, decimals: tuple[int, ...]) -> np.ndarray:
    return np.column_stack([round_half_even(v[:, j], d) for j, d in enumerate(decimals)])


def test_positions_read_back_as_the_rounded_values_bit_for_bit():
    rng = np.random.default_rng(5)
    v = np.column_stack(
        [
            rng.uniform(-180, 180, 3000),
            rng.uniform(-90, 90, 3000),
            rng.uniform(-500, 9000, 3000),
        ]
    )
    # by hand: zero, tiny, negative below 1, an integer, the widest, halves at the last digit
    v[:8] = [
        [0.0, 0.0, 0.0],
        [-0.0000000004, 1e-9, -0.0004],
        [-0.5, -0.000000001, -12.5],
        [14.0, 50.0, 400.0],
        [-179.999999999, 89.999999999, 8848.862],
        [0.0000000005, 0.0000000015, 0.0005],
        [-1.0, 1.0, -1.0],
        [100.000000001, -10.1, 0.001],
    ]
    r = _rounded(v, (9, 9, 3))
    text = fixed_point_positions(r, (9, 9, 3))
    back = np.array(json.loads(text), dtype=float)
    assert back.shape == r.shape
    assert back.tobytes() == (r + 0.0).tobytes()  # + 0.0: -0.0 reads back as 0.0
    assert text.startswith("[[") and text.endswith("]]")
    assert text.count("[") == len(r) + 1
    assert json.loads(fixed_point_positions(r[:1, :2], (0, 2))) == [[0.0, 0.0]]
    assert fixed_point_positions(np.zeros((0, 3)), (9, 9, 3)) == "[]"


def test_refuses_what_it_cannot_write():
    with pytest.raises(ValueError, match="finite"):
        fixed_point_positions(np.array([[np.nan]]), (3,))
    with pytest.raises(ValueError, match="finite"):
        fixed_point_positions(np.array([[1e8]]), (9,))
    with pytest.raises(ValueError, match="shape"):
        fixed_point_positions(np.zeros((2, 3)), (9, 9))


ORIGIN = (49.5, 15.25, 400.0)
SCENE = GisScene(
    field_xy=[(0, 0), (320, 0), (320, 220), (0, 220)],
    holes=(Zone([(180, 60), (210, 60), (210, 100), (180, 100)], "barn", "barn", 15.0),),
    obstacles=(Zone([(-40, 0), (-20, 0), (-20, 50), (-40, 50)], "trees", "obstacle", 12.0),),
)


def test_flight_map_features_json_is_the_flight_maps_features():
    t = np.linspace(0.0, 2 * np.pi, 2500)
    traj = np.column_stack([160 + 150 * np.cos(t), 110 + 100 * np.sin(t), 20 + 3 * np.sin(5 * t)])
    doc = {
        "trajectory": traj.round(3).tolist(),
        "segments": [{"start": [0.0, 10.0, 20.0], "end": [320.0, 10.0, 20.0]}],
    }
    want = flight_map_geojson(SCENE, doc, ORIGIN)["features"]
    got = flight_map_features_json(SCENE, doc, ORIGIN)
    assert [json.loads(f) for f in got] == want
    kinds = [f["properties"]["kind"] for f in want]
    assert kinds == ["field", "barn", "obstacle", "planned path", "covering segments"]
    assert all(f.startswith('{"type":"Feature",') for f in got)
    # no plan: the scene alone
    assert [json.loads(f) for f in flight_map_features_json(SCENE, None, ORIGIN)] == want[:3]


def test_path_feature_json_skips_what_path_feature_skips():
    xyz = np.array([[0.0, 0.0, 20.0], [np.nan, 1.0, 20.0], [10.0, 5.0, 21.5]])
    got = json.loads(path_feature_json(xyz, ORIGIN, "flown track", "flown track"))
    assert got == path_feature(xyz, ORIGIN, "flown track", "flown track")
    assert len(got["geometry"]["coordinates"]) == 2


def test_round_half_even_gives_python_rounds_doubles_bit_for_bit():
    """The vectorised round of the map's coordinates (lon/lat to 9 decimals, altitudes to 3)
    and of plan.json's trajectory (rows of 3) is Python's round(float(v), n) exactly, ties and
    near-ties included, in arrays of any shape."""
    rng = np.random.default_rng(7)
    near = np.array([0.5, 1.5, 2.5, -0.5, 0.0015, 12.1234567895, -96.13058007949999, 1e300])
    specials = np.array([0.0, -0.0, -1e-12, np.nan, np.inf, -np.inf])
    for nd in (3, 9):
        v = np.concatenate(
            [rng.uniform(-s, s, 20000) for s in (1e-3, 1.0, 100.0, 180.0, 1e5)] + [near, specials]
        )
        got = round_half_even(v, nd)
        want = np.array([round(float(x), nd) for x in v])
        assert np.array_equal(got.view(np.int64), want.view(np.int64)), nd
        # rows: the near-ties, rounded one by one, land where they were
        rows = round_half_even(v.reshape(-1, 2), nd)
        assert np.array_equal(rows.view(np.int64), want.reshape(-1, 2).view(np.int64)), nd
