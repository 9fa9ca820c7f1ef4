"""Numbers of the study, computed from the runs' grid files: remap onto a coarser grid, L1
distances, practical orders, total variation, the saturation fit of a fixed-grid sweep, the time
needed to reach an error."""
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "python"))
from picgas.io import read_output  # noqa: E402  (the picgas package of this source tree)

FIELDS = ("x", "rho", "u", "e", "p")


def read_grid(path):
    """dict of /grid arrays (x, rho, u, e, p) and the root attributes (key 'attrs'), by picgas.io."""
    out = read_output(path)
    d = {k: np.asarray(out.grid[k], dtype=float).reshape(-1) for k in FIELDS}
    d["attrs"] = out.attrs
    return d


def remap(g, n, xmin=0.0, xmax=1.0):
    """Conservative averages of the piecewise-constant grid g onto n equal cells of [xmin, xmax],
    as picgas does for -pic_reference: density, momentum and internal energy averaged (u = <rho u>
    / <rho>, e = <rho e> / <rho>), pressure a plain average. Exact overlap integration, through
    the cumulative integrals of the source cells."""
    x = g["x"]
    h = (x[-1] - x[0]) / (x.size - 1)
    edges = np.concatenate(([x[0] - 0.5 * h], x + 0.5 * h))
    tgt = np.linspace(xmin, xmax, n + 1)

    def avg(q):
        cum = np.concatenate(([0.0], np.cumsum(q * h)))
        return np.diff(np.interp(tgt, edges, cum)) / np.diff(tgt)

    rho = avg(g["rho"])
    safe = np.where(rho > 0, rho, 1.0)
    return {"x": 0.5 * (tgt[1:] + tgt[:-1]), "rho": rho, "u": np.where(rho > 0, avg(g["rho"] * g["u"]) / safe, 0.0),
            "e": np.where(rho > 0, avg(g["rho"] * g["e"]) / safe, 0.0), "p": avg(g["p"])}


def l1(a, b, q="rho", xmin=0.0, xmax=1.0):
    """sum_i |a_i - b_i| h of field q, a and b on the same grid"""
    return float(np.sum(np.abs(a[q] - b[q])) * (xmax - xmin) / a[q].size)


def distance(a, b, n, q="rho"):
    """L1 distance of two grids after remapping both onto n cells"""
    return l1(remap(a, n), remap(b, n), q)


def orders(errors):
    """practical orders alpha_k = log2(E_k / E_{k+1}) (27)"""
    e = list(errors)
    return [math.log2(e[i] / e[i + 1]) if e[i] > 0 and e[i + 1] > 0 else float("nan") for i in range(len(e) - 1)]


def total_variation(q):
    return float(np.sum(np.abs(np.diff(q))))


def saturation_fit(ppc, err):
    """Least-squares fit E(n) = E_inf + C / sqrt(n): on a fixed grid the error is the grid's own
    error plus the counting noise, which falls as the square root of the particle count."""
    n = np.asarray(ppc, dtype=float)
    A = np.vstack([np.ones_like(n), n ** -0.5]).T
    (e_inf, c), *_ = np.linalg.lstsq(A, np.asarray(err, dtype=float), rcond=None)
    return float(e_inf), float(c)


def pareto(points):
    """The runs that no faster run beats: (time, error) sorted by time, error strictly falling."""
    out = []
    for t, e in sorted(points):
        if not out or e < out[-1][1]:
            out.append((t, e))
    return out


def time_to_error(points, target):
    """Time to reach L1 error `target` along a family of runs [(time, error), ...] (a sweep):
    log-log interpolation between the cheapest run at or below the target and the one before it
    on the family's Pareto front. Returns (time, exact) with exact False when the cheapest run
    is already below the target (the time is then an upper bound), or (None, False) when no run
    reaches it."""
    front = pareto(points)
    for i, (t, e) in enumerate(front):
        if e <= target:
            if i == 0:
                return t, False
            t0, e0 = front[i - 1]
            w = math.log(target / e0) / math.log(e / e0)
            return math.exp(math.log(t0) + w * math.log(t / t0)), True
    return None, False


def nice_levels(lo, hi, count=5):
    """'Round' error levels (1, 2, 3, 5 x 10^k) between lo and hi, at most count of them, spread in log."""
    if not (lo > 0 and hi > lo):
        return []
    cands = [m * 10.0 ** k for k in range(int(math.floor(math.log10(lo))) - 1, int(math.ceil(math.log10(hi))) + 1)
             for m in (1, 2, 3, 5)]
    cands = [c for c in cands if lo <= c <= hi]
    if len(cands) <= count:
        return cands
    idx = np.unique(np.round(np.linspace(0, len(cands) - 1, count)).astype(int))
    return [cands[i] for i in idx]


def plateau_tv(g, intervals, q):
    """total variation of field q over the cells whose centres lie in the given intervals"""
    tv = 0.0
    for a, b in intervals:
        sel = (g["x"] > a) & (g["x"] < b)
        tv += total_variation(g[q][sel])
    return tv


def geomean(v):
    v = [x for x in v if x > 0 and math.isfinite(x)]
    return math.exp(sum(math.log(x) for x in v) / len(v)) if v else float("nan")


def mean(v):
    """mean of the finite values (NaN if there are none)"""
    v = [x for x in v if isinstance(x, (int, float)) and math.isfinite(x)]
    return sum(v) / len(v) if v else float("nan")
