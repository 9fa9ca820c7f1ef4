#!/usr/bin/python3
"""Time to a given L1 density error on the blast wave: picgas's PIC schemes at few particles per
cell against PyClaw, in one run on one machine (issue 16's comparison; the README quotes it).

    /usr/bin/python3 study/pic_vs_pyclaw.py [--error 0.03] [--out out/pic-vs-pyclaw] [--repeat 3]

Every run is on one core, one after the other. The reference is the study's: picgas's lagrange
scheme at 12800 zones (made once, about 1.5 minutes, kept in --out). PyClaw 5.14 (the classic
solver, Roe with the entropy fix, MC limiter, CFL 0.9: study/pyclaw_run.py) runs at 800, 1600 and
3200 cells in a virtual environment made in --out with pip (once: a few minutes, needs Debian's
python3-venv and gfortran); picgas's classic and individual schemes (linear interpolation, the
blast wave's defaults) at the cells x particles per cell below. Times: picgas's wall= (the solve)
and PyClaw's controller.run(), each the best of --repeat runs. The time to reach the error is
interpolated log-log between the two runs of a family (the same cells) that bracket it.

Exit status: 0, 1 if a run failed, 2 for bad arguments.
"""
import argparse
import json
import math
import re
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np

HERE = Path(__file__).resolve().parent
PYCLAW = "clawpack==5.14.0"
PIC_RUNS = [(800, 25), (800, 50), (1600, 10), (1600, 25), (1600, 50), (3200, 10), (3200, 25)]
CLAW_CELLS = (800, 1600, 3200)
REF_ZONES = 12800


def run(cmd, **kw):
    p = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, **kw)
    if p.returncode:
        sys.exit("pic_vs_pyclaw: failed (%d): %s\n%s" % (p.returncode, " ".join(map(str, cmd)), p.stderr[-2000:]))
    return p.stdout


def summary(text, prefix):
    line = [ln for ln in text.splitlines() if ln.startswith(prefix)][-1]
    return dict(re.findall(r"(\w+)=(\S+)", line))


def time_to(points, E):
    """log-log interpolation of (time, error) points of one family at error E; None if not bracketed"""
    pts = sorted(points, key=lambda te: te[1])
    for (t0, e0), (t1, e1) in zip(pts, pts[1:]):
        if e0 <= E <= e1:
            if e0 == e1:
                return min(t0, t1)
            w = math.log(E / e0) / math.log(e1 / e0)
            return math.exp((1 - w) * math.log(t0) + w * math.log(t1))
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--error", type=float, default=0.03)
    ap.add_argument("--out", default="out/pic-vs-pyclaw")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--picgas", default=str(HERE.parent / "build" / "bin" / "picgas"))
    a = ap.parse_args()
    if not (a.error > 0) or a.repeat < 1:
        ap.error("--error must be > 0 and --repeat >= 1")
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    ref = out / ("blastwave-lagrange-%d.h5" % REF_ZONES)
    if not ref.exists():
        print("the reference: lagrange at %d zones" % REF_ZONES, flush=True)
        run([a.picgas, "-pic_scene", "blastwave", "-pic_scheme", "lagrange", "-pic_da_grid_x", REF_ZONES, "-pic_output", ref])
    with h5py.File(ref, "r") as f:
        refrho = f["grid/rho"][:]
    venv = out / "pyclaw-venv"
    py = venv / "bin" / "python"
    if not (venv / "installed").exists():
        print("PyClaw: %s into %s (once, a few minutes)" % (PYCLAW, venv), flush=True)
        run([sys.executable, "-m", "venv", venv])
        run([py, "-m", "pip", "install", "-q", "numpy", PYCLAW])
        (venv / "installed").write_text(PYCLAW + "\n")

    rows, fams = [], {}
    for n in CLAW_CELLS:
        npy = out / ("pyclaw-%d.npy" % n)
        kv = summary(run([py, HERE / "pyclaw_run.py", "blastwave", n, npy, a.repeat], cwd=out), "pyclaw:")
        err = float(np.abs(np.load(npy) - refrho.reshape(n, -1).mean(axis=1)).sum() / n)
        npy.unlink()
        rows.append(("PyClaw", n, "", float(kv["wall"]), int(kv["steps"]), err))
        fams.setdefault(("PyClaw", ""), []).append((float(kv["wall"]), err))
        print("%-10s %5d cells           wall %7.3f s  steps %6d  L1 %.4e" % (rows[-1][0], n, rows[-1][3], rows[-1][4], err), flush=True)
    for scheme in ("individual", "classic"):
        for n, ppc in PIC_RUNS:
            best = None
            for _ in range(a.repeat):
                kv = summary(run([a.picgas, "-pic_scene", "blastwave", "-pic_scheme", scheme, "-pic_interp", "linear",
                                  "-pic_da_grid_x", n, "-pic_ppc", ppc, "-pic_reference", ref, "-pic_output", "none"]), "picgas:")
                if best is None or float(kv["wall"]) < float(best["wall"]):
                    best = kv
            rows.append((scheme, n, ppc, float(best["wall"]), int(best["steps"]), float(best["l1_rho"])))
            fams.setdefault((scheme, n), []).append((float(best["wall"]), float(best["l1_rho"])))
            print("%-10s %5d x %4d ppc  wall %7.3f s  steps %6d  L1 %.4e" % rows[-1], flush=True)
    (out / "runs.json").write_text(json.dumps(rows, indent=1))

    tc = time_to(fams[("PyClaw", "")], a.error)
    print("\ntime to L1 = %g (log-log between the runs that bracket it):" % a.error)
    print("  PyClaw: %s" % ("%.3g s" % tc if tc else "not bracketed"))
    best = None
    for (scheme, n), pts in fams.items():
        if scheme == "PyClaw":
            continue
        t = time_to(pts, a.error)
        if t is not None:
            print("  %s at %d cells: %.3g s%s" % (scheme, n, t, " (%.2fx PyClaw)" % (t / tc) if tc else ""))
            best = min(best or (t, scheme, n), (t, scheme, n))
    if best and tc:
        print("the fastest PIC configuration: %s at %d cells, %.2fx PyClaw's time" % (best[1], best[2], best[0] / tc))
    return 0


if __name__ == "__main__":
    sys.exit(main())
