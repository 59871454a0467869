"""Fit the vision model ``s(x) = a (x* - x)^n`` and ``t_obs`` to a camera's measurements.

Usage: ``python examples/fit_vision.py [CSV]`` (default ``examples/vision_errors.csv``);
``python examples/fit_vision.py --make-data CSV`` writes the shipped table again.

The table has one row per look at a gate of known width: ``distance_m`` (from the robot to
``x*``, the point from which the camera counts as exact), ``error_m`` (measured width minus
the true width) and ``duration_s`` (how long the look took). **The shipped table is
synthetic**: made by :func:`make_data` from a seeded numpy Generator with a = 0.01, n = 2 and
looks of about 2 s, so the fit below can be checked against the truth. Record your own the
same way: put a gate (a gap of known width) in front of the robot, look from a few distances
many times each, write a row per look.

The fit: the errors at each distance have a standard deviation ``s(d) = a d^n``, so
:func:`scipy.optimize.curve_fit` fits ``a d^n`` to the sample standard deviation at each
distance, each weighted by its standard error (``s / sqrt(2 (m - 1))`` for ``m`` looks), and
gives ``a`` and ``n`` with their standard errors. ``t_obs`` is the mean duration of a look
(the executive charges it per look); the slowest looks say how much ``call_timeout`` must
allow on top. Prints the fit and the ``world:`` lines of a scenario file.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from pathlib import Path

import numpy as np
from scipy.optimize import curve_fit

HERE = Path(__file__).resolve().parent
DATA = HERE / "vision_errors.csv"
#: The synthetic camera of the shipped table.
TRUE_A, TRUE_N, T_OBS = 0.01, 2.0, 2.0
DISTANCES = (0.5, 1.0, 2.0, 3.0, 4.5, 6.0, 8.0)
LOOKS = 25


def make_data(path: Path, seed: int = 13) -> None:
    """Write the synthetic table: ``LOOKS`` looks from each distance, errors ~ N(0, s(d)^2)."""
    rng = np.random.default_rng(seed)
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(["distance_m", "error_m", "duration_s"])
        for d in DISTANCES:
            errors = TRUE_A * d**TRUE_N * rng.standard_normal(LOOKS)
            durations = T_OBS + rng.gamma(4.0, 0.02, LOOKS) - 0.08  # about 2 s, a few slow
            for e, t in zip(errors, durations, strict=True):
                writer.writerow([f"{d:g}", f"{e:.6f}", f"{t:.4f}"])


def noise(d: np.ndarray, a: float, n: float) -> np.ndarray:
    """The model's standard deviation of a look from distance ``d`` to x* [m]."""
    sigma: np.ndarray = a * np.power(d, n)
    return sigma


def fit(path: Path) -> dict[str, float]:
    """``a``, ``n`` (with standard errors ``a_se``, ``n_se``), ``t_obs`` and ``t_slow``."""
    with path.open(encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    distance = np.array([float(r["distance_m"]) for r in rows])
    error = np.array([float(r["error_m"]) for r in rows])
    duration = np.array([float(r["duration_s"]) for r in rows])
    d = np.unique(distance)
    counts = np.array([np.sum(distance == x) for x in d])
    sd = np.array([error[distance == x].std(ddof=1) for x in d])
    se = sd / np.sqrt(2.0 * (counts - 1))
    (a, n), covariance = curve_fit(noise, d, sd, p0=(sd[0] / d[0], 1.0), sigma=se)
    a_se, n_se = (math.sqrt(v) for v in np.diag(covariance))
    return {
        "a": float(a), "a_se": a_se, "n": float(n), "n_se": n_se,
        "t_obs": float(duration.mean()), "t_slow": float(np.quantile(duration, 0.99)),
        "looks": float(len(rows)), "distances": float(d.size),
    }  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("csv", nargs="?", default=str(DATA), help="table of looks (CSV)")
    parser.add_argument("--make-data", action="store_true", help="write the synthetic table")
    args = parser.parse_args(argv)
    path = Path(args.csv)
    if args.make_data:
        make_data(path)
        print(f"wrote {path}: {len(DISTANCES) * LOOKS} synthetic looks")
        return 0
    f = fit(path)
    print(f"{path.name}: {f['looks']:.0f} looks from {f['distances']:.0f} distances")
    print(f"  vision_a = {f['a']:.4f} ± {f['a_se']:.4f} m^(1-n)   (synthetic truth {TRUE_A})")
    print(f"  vision_n = {f['n']:.3f} ± {f['n_se']:.3f}           (synthetic truth {TRUE_N:g})")
    print(f"  t_obs    = {f['t_obs']:.3f} s (mean look); 99% of looks within {f['t_slow']:.3f} s")
    print("as a scenario's world section:")
    print(f"  world:\n    vision_a: {f['a']:.4g}\n    vision_n: {f['n']:.3g}")
    print(f"    t_obs: {f['t_obs']:.3g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
