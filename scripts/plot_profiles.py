#!/usr/bin/python3
"""Plot picgas profiles: velocity, density, specific internal energy and pressure against x.

    plot_profiles.py FILE.h5 [FILE2.h5 ...] -o OUT.png [--labels a,b] [--exact] [--particles]
    plot_profiles.py --xt SERIES.h5 -o OUT.png [--field rho|u|p|e] [--linear]

Reads /grid/x, /grid/u, /grid/rho, /grid/e, /grid/p of each picgas HDF5 file (and, with
--particles, /particles/x and /particles/rho, drawn as small dots in the density panel) and the
root attributes scene, scheme, interp, ppc, cells, time for the title and legend. --exact adds
the exact solution: the file's /exact (its cell averages, which picgas writes for every scene
that has one: sod, vacuum, riemann, toro1-5, leblanc, noh, sedov, water), else for an older file
of sod or vacuum the Riemann solution computed here; the blastwave has none. --xt draws an x-t diagram of one field (default rho, log colour scale unless
--linear) from a time series (-pic_output_series: /data/<step>/meshes/<field> and
/data/<step>/picgas/faces of every iteration). Run with Debian's /usr/bin/python3 (h5py, numpy,
matplotlib).
"""
import argparse
import math
import os
import sys

import numpy as np
import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


# ---------------------------------------------------------------------------------------------
# Attributes: h5py gives str, bytes, numpy scalars or 1-element arrays depending on how they
# were written (PETSc writes strings as fixed-length byte strings, scalars sometimes as arrays).


def _plain(v):
    if isinstance(v, np.ndarray):
        if v.size == 0:
            return None
        v = v.reshape(-1)[0] if v.size == 1 else v.tolist()
    if isinstance(v, (bytes, np.bytes_)):
        return bytes(v).decode("utf-8", "replace").rstrip("\x00").strip()
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, list):
        return [_plain(x) for x in v]
    if isinstance(v, str):
        return v.rstrip("\x00").strip()
    return v


def attr(f, name, default=None):
    try:
        if name in f.attrs:
            return _plain(f.attrs[name])
    except (OSError, TypeError, ValueError):
        pass
    return default


def as_float(v, default=float("nan")):
    try:
        return float(v)
    except (TypeError, ValueError):
        return default


def as_int(v, default=None):
    try:
        return int(round(float(v)))
    except (TypeError, ValueError):
        return default


# ---------------------------------------------------------------------------------------------
# Files written before picgas wrote /exact: the Riemann solution of sod and vacuum from the picgas
# package's solver (python/picgas/exact.py, vacuum on the right included).

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
from picgas.exact import SCENES, RiemannSolution  # noqa: E402

SCENE_RIEMANN = {name: SCENES[name][:3] for name in ("sod", "vacuum")}  # (left, right, x0)


def riemann_sample(g, L, R, x0, t, x):
    """rho, u, p, e at positions x and time t > 0; u and e are NaN in vacuum."""
    rho, u, p = RiemannSolution(L, R, x0, g).sample(x, t)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = np.where(rho > 0, u, np.nan)
        e = np.where(rho > 0, p / ((g - 1.0) * np.where(rho > 0, rho, 1.0)), np.nan)
    return rho, u, p, e


# ---------------------------------------------------------------------------------------------


def read_file(path, want_particles):
    d = {"path": path}
    with h5py.File(path, "r") as f:
        for k in ("x", "u", "rho", "e", "p"):
            name = f"/grid/{k}"
            if name not in f:
                raise KeyError(f"{path}: no dataset {name}")
            d[k] = np.asarray(f[name][...], dtype=float).reshape(-1)
        for k in ("scene", "scheme", "interp"):
            v = attr(f, k)
            d[k] = str(v) if v is not None else "?"
        d["time"] = as_float(attr(f, "time"))
        d["ppc"] = as_int(attr(f, "ppc"))
        d["cells"] = as_int(attr(f, "cells"), len(d["x"]))
        d["steps"] = as_int(attr(f, "steps"))
        d["gamma"] = as_float(attr(f, "gamma"))
        if "/exact/rho" in f:  # the exact solution's cell averages, written by picgas (src/io.c)
            d["exact"] = {k: np.asarray(f[f"/exact/{k}"][...], dtype=float).reshape(-1) for k in ("rho", "u", "p", "e")}
        if want_particles and "/particles/x" in f and "/particles/rho" in f:
            d["px"] = np.asarray(f["/particles/x"][...], dtype=float).reshape(-1)
            d["prho"] = np.asarray(f["/particles/rho"][...], dtype=float).reshape(-1)
    return d


def plot_xt(series, field, out, log, dpi):
    """x-t diagram of field from a picgas series: one row per iteration, on its own faces."""
    with h5py.File(series, "r") as f:
        if "data" not in f:
            raise KeyError("%s is not a picgas series (no /data; write one with -pic_output_series)" % series)
        its = sorted((int(k) for k in f["data"] if "time" in f["data"][k].attrs))
        if len(its) < 2:
            raise KeyError("%s holds %d complete iterations: an x-t diagram needs two or more" % (series, len(its)))
        t = np.array([float(f["data"][str(i)].attrs["time"]) for i in its])
        q = [f["data"][str(i)]["meshes"][field][...] for i in its]
        faces = [f["data"][str(i)]["picgas"]["faces"][...] for i in its]
        scene = _plain(f.attrs.get("picgas_scene", b"?"))
    tedge = np.concatenate(([t[0] - 0.5 * (t[1] - t[0])], 0.5 * (t[1:] + t[:-1]), [t[-1] + 0.5 * (t[-1] - t[-2])]))
    tedge = np.maximum(tedge, 0.0)
    fig, ax = plt.subplots(figsize=(9, 6))
    norm = matplotlib.colors.LogNorm() if log and min(v.min() for v in q) > 0 else None
    vmin, vmax = min(v.min() for v in q), max(v.max() for v in q)
    for k in range(len(its)):
        X, T = np.meshgrid(faces[k], tedge[k:k + 2])
        m = ax.pcolormesh(X, T, q[k][None, :], shading="flat", cmap="viridis",
                          norm=matplotlib.colors.LogNorm(vmin, vmax) if norm is not None else None,
                          vmin=None if norm is not None else vmin, vmax=None if norm is not None else vmax)
    fig.colorbar(m, ax=ax, label=field)
    ax.set_xlabel("x")
    ax.set_ylabel("t")
    ax.set_title("%s: %s over x and t (%d iterations)" % (scene, field, len(its)))
    fig.tight_layout()
    fig.savefig(out, dpi=dpi)
    return 0


def main():
    ap = argparse.ArgumentParser(description="Plot picgas profiles (u, rho, e, p against x) from HDF5 files.")
    ap.add_argument("files", nargs="*", metavar="FILE.h5")
    ap.add_argument("--xt", metavar="SERIES.h5", help="an x-t diagram of --field from a time series (-pic_output_series)")
    ap.add_argument("--field", default="rho", choices=["rho", "u", "p", "e"], help="the field of --xt")
    ap.add_argument("--linear", action="store_true", help="linear colour scale for --xt (default: log for positive fields)")
    ap.add_argument("-o", "--output", required=True, metavar="OUT.png")
    ap.add_argument("--labels", default=None, help="comma-separated legend labels, one per file")
    ap.add_argument("--exact", action="store_true", help="add the exact solution (the file's /exact where picgas wrote one)")
    ap.add_argument("--particles", action="store_true", help="draw the particles' density /particles/rho as dots")
    ap.add_argument("--max-particles", type=int, default=200000, help="subsample the particle dots to at most this many per file")
    ap.add_argument("--gamma", type=float, default=None, help="gamma for --exact (default: file attribute gamma, else 1.4)")
    ap.add_argument("--dpi", type=int, default=150)
    args = ap.parse_args()
    if args.xt:
        if args.files:
            print("plot_profiles: error: --xt takes one series and no other files", file=sys.stderr)
            return 2
        try:
            return plot_xt(args.xt, args.field, args.output, not args.linear, args.dpi)
        except (OSError, KeyError) as exc:
            print(f"plot_profiles: error: {exc}", file=sys.stderr)
            return 1
    if not args.files:
        print("plot_profiles: error: no FILE.h5 given (or --xt SERIES.h5)", file=sys.stderr)
        return 2

    labels = None
    if args.labels is not None:
        labels = args.labels.split(",")
        if len(labels) != len(args.files):
            print(f"plot_profiles: error: {len(labels)} labels for {len(args.files)} files", file=sys.stderr)
            return 2
    try:
        data = [read_file(p, args.particles) for p in args.files]
    except (OSError, KeyError) as exc:
        print(f"plot_profiles: error: {exc}", file=sys.stderr)
        return 1

    def common(key):
        vals = {str(d[key]) for d in data}
        return vals.pop() if len(vals) == 1 else None

    if labels is None:
        varying = [k for k in ("scheme", "interp", "ppc", "cells") if common(k) is None]
        if len(data) == 1:
            labels = ["picgas"]
        elif varying:
            labels = [" ".join(f"{k}={d[k]}" for k in varying) for d in data]
        else:
            labels = [os.path.splitext(os.path.basename(d["path"]))[0] for d in data]

    title = []
    for k, fmt in (("scene", "{}"), ("scheme", "{}"), ("interp", "{}"), ("ppc", "ppc={}"), ("cells", "cells={}")):
        v = common(k)
        if v is not None and v != "?" and v != "None":
            title.append(fmt.format(v))
    t = common("time")
    if t is not None and not math.isnan(float(t)):
        title.append(f"t={float(t):.4g}")

    fig, axes = plt.subplots(2, 2, figsize=(11, 8), sharex=True)
    panels = [("u", "velocity u"), ("rho", "density ρ"), ("e", "specific internal energy e"), ("p", "pressure p")]
    many = len(data) > 1
    for j, d in enumerate(data):
        style = dict(lw=1.2, label=labels[j])
        if not many:
            style.update(marker=".", ms=3)
        for ax, (k, _) in zip(axes.flat, panels):
            ax.plot(d["x"], d[k], **style)
        if "prho" in d and d["px"].size:
            step = max(1, d["px"].size // max(1, args.max_particles))
            axes[0, 1].plot(d["px"][::step], d["prho"][::step], ".", ms=1, alpha=0.3, ls="none",
                            color=axes[0, 1].lines[-1].get_color(), label=f"{labels[j]} particles", rasterized=True)

    if args.exact:
        done = set()
        for d in data:
            scene = d["scene"]
            key = (scene, d["time"])
            if key in done:
                continue
            done.add(key)
            if "exact" in d:
                # the file's own: the cell averages of the scene's exact solution (every scene that has one)
                for ax, (k, _) in zip(axes.flat, panels):
                    ax.step(d["x"], d["exact"][k], "k--", where="mid", lw=0.9, alpha=0.8, zorder=3,
                            label=f"exact t={d['time']:.4g} (cell averages)")
                continue
            if scene not in SCENE_RIEMANN or not (d["time"] > 0):
                print(f"plot_profiles: no exact solution for scene '{scene}' at t={d['time']}, --exact ignored",
                      file=sys.stderr)
                continue
            g = args.gamma if args.gamma is not None else (d["gamma"] if d["gamma"] > 1 else 1.4)
            L, R, x0 = SCENE_RIEMANN[scene]
            h = (d["x"][-1] - d["x"][0]) / max(1, len(d["x"]) - 1)
            xe = np.linspace(d["x"][0] - 0.5 * h, d["x"][-1] + 0.5 * h, 2001)
            rho, u, p, e = riemann_sample(g, L, R, x0, d["time"], xe)
            ex = {"rho": rho, "u": u, "p": p, "e": e}
            for ax, (k, _) in zip(axes.flat, panels):
                ax.plot(xe, ex[k], "k--", lw=0.9, alpha=0.8, zorder=3, label=f"exact t={d['time']:.4g}")

    for ax, (_, name) in zip(axes.flat, panels):
        ax.set_title(name, fontsize=10)
        ax.grid(True, alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("x")
    axes[0, 1].legend(fontsize=8, loc="best", markerscale=4)
    fig.suptitle("picgas: " + ", ".join(title) if title else "picgas")
    fig.tight_layout()
    out_dir = os.path.dirname(os.path.abspath(args.output))
    os.makedirs(out_dir, exist_ok=True)
    fig.savefig(args.output, dpi=args.dpi)
    print(f"plot_profiles: wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
