"""Long arrays of rounded numbers, rounded and written as JSON text by numpy rather than number by
number.

`round_half_even` rounds a whole array as Python's `round` rounds each number, to the same
doubles: plan.json's sampled trajectory (`sim.log.plan_io`, 37 000 numbers for the demo, ~50 ms
number by number) and the map's positions (`sim.gis_export`).

A flight log's map (/geojson, `sim.gis_export.flight_map_features_json`) holds the planned path,
one [lon, lat, alt] position a metre: 12 000 positions for the demo, whose 37 000 numbers cost
`json.dumps` ~20 ms (Python formats each float, from a list built for it) in every log a sweep
writes (issue 22). The numbers are rounded to a fixed number of decimals already (9 for
degrees, 3 for metres), so their text is fixed-point: `fixed_point_columns` writes the digits
of a whole column at once, as bytes, from the integer `rint(v * 10^d)` (its integer part right
aligned, padded with spaces, the JSON whitespace that may precede a value (RFC 8259, section 2),
then `d` decimals, trailing zeros kept), in a few milliseconds.

The text is not json.dumps's (padding, trailing zeros) but reads back as the same numbers:
`rint(v * 10^d) / 10^d` read as the decimal it prints is the double nearest to it, which is
the value rounded to `d` decimals (`round_half_even`'s), bit for bit; -0.0 reads
back as 0.0 (tests). Values must be finite, and below 2^53 / 10^d in magnitude.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

_SPACE, _MINUS, _DOT, _ZERO = 32, 45, 46, 48


def round_half_even(values: np.ndarray, ndigits: int) -> np.ndarray:
    """`round(float(v), ndigits)` of every value, in numpy: the same doubles.

    Python's round takes the integer nearest to v 10^n (the exact product; ties to even), then
    the double nearest to that integer / 10^n. Here the product is a double, within half an
    ulp of the exact one, so its nearest integer is the same one unless it lies within an ulp
    of a half; the division by the exact 10^n is correctly rounded. The few values that near a
    half (or too large for the shortcut) go through Python's round itself."""
    v = np.asarray(values, dtype=float)
    scale = 10.0**ndigits
    with np.errstate(over="ignore", invalid="ignore"):
        y = v * scale
        out = np.rint(y) / scale
        near_half = np.abs(y - np.floor(y) - 0.5) <= 2.0 * np.spacing(np.abs(y))
        safe = (np.abs(y) < 2.0**52) & ~near_half
    flat_v, flat_out = v.reshape(-1), out.reshape(-1)  # out is its own: a view of it
    for i in np.flatnonzero(~safe).tolist():
        flat_out[i] = round(float(flat_v[i]), ndigits)
    return out


def _column(v: np.ndarray, decimals: int) -> np.ndarray:
    """(n, w) uint8: the fixed-point text of each value, right aligned in a common width."""
    scaled = v * 10.0**decimals
    if not np.all(np.isfinite(scaled)) or np.any(np.abs(scaled) >= 2.0**53):
        raise ValueError("fixed-point JSON numbers must be finite and below 2^53 / 10^decimals")
    iv = np.rint(scaled).astype(np.int64)
    ip, fp = np.divmod(np.abs(iv), 10**decimals)
    n = len(v)
    width = len(str(int(ip.max()))) if n else 1
    idig = (ip[:, None] // (10 ** np.arange(width - 1, -1, -1, dtype=np.int64))) % 10
    shown = np.cumsum(idig != 0, axis=1) > 0
    shown[:, -1] = True  # the units digit, 0 too
    text = np.full((n, width + 1), _SPACE, dtype=np.uint8)  # one more column: room for "-"
    text[:, 1:] = np.where(shown, idig + _ZERO, _SPACE)
    neg = np.flatnonzero(iv < 0)
    text[neg, np.argmax(shown[neg], axis=1)] = _MINUS  # just left of the first digit shown
    if not decimals:
        return text
    fdig = (fp[:, None] // (10 ** np.arange(decimals - 1, -1, -1, dtype=np.int64))) % 10
    dot = np.full((n, 1), _DOT, np.uint8)
    return np.concatenate([text, dot, (fdig + _ZERO).astype(np.uint8)], axis=1)


def fixed_point_positions(values: np.ndarray, decimals: Sequence[int]) -> str:
    """The JSON array of the rows of `values` (n, k), each an array of k numbers, column j
    with `decimals[j]` decimals: "[[ 14.417800000, 50.077100000,   400.000],...]"."""
    v = np.asarray(values, dtype=float)
    if v.ndim != 2 or v.shape[1] != len(decimals):
        raise ValueError(f"values must have shape (n, {len(decimals)}), got {v.shape}")
    n = v.shape[0]
    if n == 0:
        return "[]"

    def char(c: str) -> np.ndarray:
        return np.full((n, 1), ord(c), dtype=np.uint8)

    parts = [char("[")]
    for j, d in enumerate(decimals):
        parts += [char(",")] if j else []
        parts.append(_column(v[:, j], int(d)))
    parts += [char("]"), char(",")]
    return "[" + np.concatenate(parts, axis=1).tobytes()[:-1].decode("ascii") + "]"
