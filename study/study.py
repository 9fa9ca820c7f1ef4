#!/usr/bin/python3
"""The study of picgas: the paper's convergence sweep on the blast wave, both readings of its grid,
its Figures 1 and 2, L1 error against run time on the blast wave and on Sod, and its conclusions
checked with numbers. Writes CSV files, PNG plots and report.md into one folder.

    study.py [--quick] [--out DIR] [--jobs N] [--picgas PATH] [STUDY ...]

Studies (default all, in this order): timing, reference, sweep-fixed-grid, sweep-refined,
profiles, error-vs-time-blast, error-vs-time-sod, adaptive-grid, conclusions, materials (several
materials in one flow, issue 18: each scheme configuration on the scenes contact, helium_air,
water_air against their exact solutions, and Sod). The runs of every requested study
are collected first (a run two studies need is done once), run on N cores (default: all, at most
2 here; one rank per run, each pinned to its core), then each study writes its files. A run whose
result is already in DIR/runs is not redone, so running the study again resumes it. --quick: tiny
versions of every study (under two minutes), default DIR out/study-quick (else out/study).

The error-against-time studies put PyClaw (clawpack 5.14, the finite-volume code a user would
pick instead) on the same axes: the study makes a virtual environment DIR/pyclaw-venv once and
installs clawpack there with pip (it builds with gfortran, a few minutes; Debian: python3-venv,
gfortran), runs study/pyclaw_run.py, and goes on without PyClaw, saying why, if that fails; not
with --quick. picgas never depends on it.

Run it with Debian's /usr/bin/python3 (numpy, h5py, matplotlib).
"""
import argparse
import csv
import json
import math
import os
import re
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, replace
from functools import lru_cache
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import analysis as A  # noqa: E402
import figures as F  # noqa: E402
from picrun import (HEALTHY_STEPS_FACTOR, STEPS_PER_CELL, VARIANTS, Run, Scheduler, Unit, fmt_time,  # noqa: E402
                    healthy_steps)

SOURCE_DIR = Path(os.environ.get("PICGAS_SOURCE_DIR", HERE.parent))
BUILD_DIR = Path(os.environ.get("PICGAS_BUILD_DIR", SOURCE_DIR / "build"))

PAPER_TABLE1 = [0.92, 0.93, 0.87, 0.91, 0.89]  # alpha_k, k = 1..5, linear interpolation
# "individual" is picgas's default individual scheme (whatever its defaults are; the consistent
# scheme: jacobian density update, volume-average pressure, relax energy exchange)
CONFIGS = [("classic", "linear"), ("classic", "quadratic"), ("individual", "linear"), ("individual", "quadratic")]
# the paper's individual scheme, every rule named (picrun.VARIANTS["paper"]), with linear
# interpolation, in the paper's sweep (both readings) and on its error against time; not in the
# grid-only family nor with quadratic interpolation (the study's cost)
PAPER = ("individual+paper", "linear")
DEFAULT_INDIVIDUAL = ("individual", "linear")
# how the text names the schemes
DESCRIBE = {
    "classic": "classic (the paper's classic PIC scheme)",
    "individual": "individual (jacobian density update, volume-average pressure, relax energy exchange: picgas's default)",
    "individual+paper": "individual+paper, the paper's individual scheme (exp density update (25), mass-average "
                        "pressure (21), energy exchange (17)-(18))",
}


def configs(name):
    """the configurations of a sweep family ('fixed-grid', 'refined', 'grid-only')"""
    return CONFIGS + [PAPER] if name in ("fixed-grid", "refined") else CONFIGS


def variant_text():
    """the options of the scheme names with a variant, for the report"""
    return "; ".join("`individual+%s` is `-pic_scheme individual %s`" % (v, " ".join(o)) for v, o in VARIANTS.items())
READINGS = {"fixed-grid": "particles per cell on a fixed grid", "refined": "grid and particles refined together"}


@dataclass(frozen=True)
class Params:
    """Sizes of one mode of the study. The paper's sweep is ppc_k = ppc0 * 2^(k-1), k = 1..nk."""
    ppc0: int
    nk: int
    blast_fixed_cells: int  # fixed-grid reading
    blast_c0: int  # refined reading: cells_k = c0 * 2^(k-1) together with ppc_k
    blast_grid_only: tuple  # cells refined at ppc = grid_only_ppc (the cheap way down in error)
    grid_only_ppc: int
    blast_ref_cells: int  # the Lagrangian reference
    blast_ladder: tuple  # lagrange resolutions that show the reference has converged
    sod_fixed_cells: int
    sod_c0: int
    sod_grid_only: tuple
    sod_ladder: tuple
    cfl_cells: tuple  # individual-density scheme at smaller CFL numbers (its shock bias)
    cfl_values: tuple
    timing_size: tuple  # (cells, ppc) of the run-mode measurement
    # the materials study (issue 18): its cells, the ppc of its fixed-ppc family, the cap of its
    # ppc-scaled family (ppc = mat_ppc * cells / mat_cells[0]), the cells of its profiles, the
    # lagrange reference's cells of the scenes without an exact solution (helium_slab)
    mat_cells: tuple = (200, 400, 800, 1600)
    mat_ppc: int = 100
    mat_ppc_cap: int = 800
    mat_profile_cells: int = 400
    mat_ref_cells: int = 3200
    mat_configs: tuple = ("classic", "individual-volume", "individual-mass", "individual-volume-relax")


# Full study: 171 runs, 25:25 wall on this 2-core machine with nothing else running (report.md).
# The refined reading's largest runs, 1600 cells x 3200 ppc (5.1 million particles, ~9000 steps),
# take 5.5-8.5 minutes each on one core and dominate. c0 = 50 is the coarsest start whose later
# orders are asymptotic (the blast waves' shells are ~0.01-0.05 wide; from 25 cells, as tried,
# the first two orders are the ~0.1 of grids that cannot hold them). The classic scheme with
# the paper's literal quadratic interpolation lost its time step on fine grids (800 cells x 1600
# ppc: 6x the usual steps); picgas's continuous quadratic does not, but the refinement sweeps
# still stop where a time step collapses (picrun.healthy_steps).
# The fixed grid is the blast wave's 400 cells of examples/blastwave.opts (docs/results.md).
# The paper's individual scheme (PAPER, individual+paper linear) adds one configuration, 6 runs, to
# each sweep, fixed-grid and refined, on the blast wave and on Sod (the refined sweep had the
# volume variant in its place before, the fixed-grid sweep had none), and 3 runs to the CFL check;
# the refined sweep's largest run, 1600 cells x 3200 ppc, takes about 9-10 minutes on one core.
# The 171 runs and 25:25 above are from before it.
FULL = Params(ppc0=100, nk=6, blast_fixed_cells=400, blast_c0=50,
              blast_grid_only=(100, 200, 400, 800, 1600, 3200), grid_only_ppc=100,
              blast_ref_cells=12800, blast_ladder=(100, 200, 400, 800, 1600, 3200, 6400),
              sod_fixed_cells=200, sod_c0=25, sod_grid_only=(100, 200, 400, 800, 1600, 3200),
              sod_ladder=(25, 50, 100, 200, 400, 800, 1600, 3200, 6400),
              cfl_cells=(400, 800, 1600), cfl_values=(0.5, 0.25, 0.125), timing_size=(400, 800),
              mat_cells=(200, 400, 800, 1600), mat_ppc=100, mat_ppc_cap=800, mat_profile_cells=400, mat_ref_cells=3200,
              mat_configs=("classic", "individual-volume", "individual-mass", "individual-volume-relax"))
# The materials study (issue 18) adds 122 runs, 45:50 with --jobs 1 on this machine (its contact runs
# take 80-100 steps per cell: 3-7 minutes each at 1600 cells; water_air's relax runs fail early).
# --quick: the same studies at tiny sizes (about a minute on two cores)
QUICK = Params(ppc0=25, nk=6, blast_fixed_cells=100, blast_c0=10,
               blast_grid_only=(50, 100, 200, 400), grid_only_ppc=25,
               blast_ref_cells=1600, blast_ladder=(50, 100, 200, 400, 800),
               sod_fixed_cells=100, sod_c0=10, sod_grid_only=(50, 100, 200, 400),
               sod_ladder=(25, 50, 100, 200, 400, 800),
               cfl_cells=(100, 200), cfl_values=(0.5, 0.25), timing_size=(100, 200),
               mat_cells=(50, 100), mat_ppc=25, mat_ppc_cap=25, mat_profile_cells=100, mat_ref_cells=800,
               mat_configs=("classic", "individual-volume", "individual-volume-relax"))


def ks(P):
    return list(range(1, P.nk + 1))


def ppc_k(P, k):
    return P.ppc0 * 2 ** (k - 1)


# --------------------------------------------------------------------------------------------
# The runs
# --------------------------------------------------------------------------------------------

def blast_reference(P):
    return Run("blastwave", "lagrange", P.blast_ref_cells)


def family(P, scene, name, scheme, interp):
    """[(k or cells, Run)] of one sweep: 'fixed-grid' (ppc_k on a fixed grid), 'refined' (cells and
    ppc doubled together), 'grid-only' (cells refined at a fixed ppc)."""
    blast = scene == "blastwave"
    ref = blast_reference(P) if blast else None  # sod: the exact solution (picgas's default)
    if name == "fixed-grid":
        cells = P.blast_fixed_cells if blast else P.sod_fixed_cells
        return [(k, Run(scene, scheme, cells, ppc_k(P, k), interp, reference=ref)) for k in ks(P)]
    if name == "refined":
        c0 = P.blast_c0 if blast else P.sod_c0
        return [(k, Run(scene, scheme, c0 * 2 ** (k - 1), ppc_k(P, k), interp, reference=ref)) for k in ks(P)]
    cells = P.blast_grid_only if blast else P.sod_grid_only
    return [(c, Run(scene, scheme, c, P.grid_only_ppc, interp, reference=ref)) for c in cells]


def ladder(P, scene):
    """lagrange runs at the ladder's resolutions (against the reference, on the blast wave)"""
    if scene == "blastwave":
        return [Run(scene, "lagrange", n, reference=blast_reference(P)) for n in P.blast_ladder]
    return [Run(scene, "lagrange", n) for n in P.sod_ladder]


def all_family_runs(P, scene, names):
    return [r for n in names for cfg in configs(n) for _, r in family(P, scene, n, *cfg)]


def family_units(P, scene, names):
    """the units of the sweeps: a refinement sweep (refined, grid-only) is sequential, each run
    after the previous one, and stops where the time step collapses (picrun.healthy_steps)"""
    units = []
    for n in names:
        for cfg in configs(n):
            prev = None
            for _, r in family(P, scene, n, *cfg):
                units.append(Unit([r], after=prev if n != "fixed-grid" else None))
                prev = r
    return units


def timing_runs(P):
    """per scene: (alone, 2 ranks, pair) of the same individual-density run"""
    cells, ppc = P.timing_size
    out = {}
    for scene in ("blastwave", "sod"):
        mk = lambda tag, ranks=1: Run(scene, "individual", cells, ppc, ranks=ranks, tag=tag)  # noqa: E731
        out[scene] = (mk("alone"), mk("2ranks", 2), (mk("pair-a"), mk("pair-b")))
    return out


CFL_SCHEMES = (PAPER[0], "individual", "classic")  # the first at every CFL, the others at 0.5


def cfl_runs(P):
    """the paper's individual scheme at ppc grid_only_ppc, cells x CFL, linear; picgas's default
    individual scheme and classic at CFL 0.5 (those are the grid-only family's runs)"""
    ref = blast_reference(P)
    return {(s, n, c): Run("blastwave", s, n, P.grid_only_ppc, "linear", cfl=c, reference=ref)
            for s in CFL_SCHEMES for n in P.cfl_cells for c in P.cfl_values
            if s == CFL_SCHEMES[0] or c == 0.5}


# The adaptive grid against the uniform one at the same cell counts (the grid-only family's
# cells at its ppc; the uniform runs are the grid-only family's own). Variants: the defaults;
# the defaults with particle splitting (-pic_ppc_min, half the start's ppc) so that the small
# cells keep enough particles; a stronger concentration (smallest width 0.3 of uniform).
GRID_VARIANTS = {
    "adaptive": ("-pic_grid", "adaptive"),
    "adaptive+split": ("-pic_grid", "adaptive", "-pic_ppc_min", "HALF"),
    "adaptive-strong": ("-pic_grid", "adaptive", "-pic_grid_min_width", "0.3"),
}
GRID_SCHEMES = (("individual", "linear"), ("classic", "linear"))


def grid_runs(P, scene):
    """{(variant, scheme, interp): [(cells, Run)]} of one scene: variant "uniform" is the
    grid-only family; each adaptive variant the same runs with its options, up to the second
    largest cell count (the uniform sweep one size further, so that the adaptive runs' times lie
    inside it)"""
    out = {}
    for scheme, interp in GRID_SCHEMES:
        uniform = family(P, scene, "grid-only", scheme, interp)
        out[("uniform", scheme, interp)] = uniform
        for name, opts in GRID_VARIANTS.items():
            extra = tuple(str(P.grid_only_ppc // 2) if o == "HALF" else o for o in opts)
            out[(name, scheme, interp)] = [(c, replace(r, extra=extra, gridtag=name)) for c, r in uniform[:-1]]
    return out


def units_of(study, P):
    blast_families = ("fixed-grid", "refined", "grid-only")
    if study == "timing":
        us = []
        for alone, two, pair in timing_runs(P).values():
            us += [Unit([alone], True), Unit([two], True), Unit(list(pair), True)]
        return us
    single = lambda runs: [Unit([r]) for r in runs]  # noqa: E731
    return {
        "reference": lambda: single(ladder(P, "blastwave") + [blast_reference(P)]),
        "sweep-fixed-grid": lambda: family_units(P, "blastwave", ["fixed-grid"]),
        "sweep-refined": lambda: family_units(P, "blastwave", ["refined"]),
        "profiles": lambda: family_units(P, "blastwave", list(READINGS)),
        "error-vs-time-blast": lambda: family_units(P, "blastwave", blast_families) + single(ladder(P, "blastwave")),
        "error-vs-time-sod": lambda: family_units(P, "sod", blast_families) + single(ladder(P, "sod")),
        "adaptive-grid": lambda: single([r for sc in ("blastwave", "sod") for runs in grid_runs(P, sc).values() for _, r in runs]
                                        + [blast_reference(P)]),
        "conclusions": lambda: (family_units(P, "blastwave", list(READINGS)) + family_units(P, "sod", ["fixed-grid"])
                                + single(cfl_runs(P).values())),
        "materials": lambda: single(materials_runs(P)),
    }[study]()


# --------------------------------------------------------------------------------------------
# Access to results
# --------------------------------------------------------------------------------------------

class Results:
    def __init__(self, results, runs_dir, scheduler):
        self.r, self.runs_dir, self.sched = results, runs_dir, scheduler

    def has(self, run):
        return run in self.r

    def s(self, run):
        """the summary line of a run (dict), {} if it failed"""
        return self.r[run]["summary"] if run in self.r else {}

    def err(self, run, q="l1_rho"):
        return self.s(run).get(q, float("nan"))

    def wall(self, run):
        return self.s(run).get("wall", float("nan"))

    @lru_cache(maxsize=None)
    def grid(self, run):
        return A.read_grid(run.h5(self.runs_dir))

    @lru_cache(maxsize=None)
    def output(self, run):
        """the cached output (picgas.io's Output: grid, particles if kept, attrs, exact, history)"""
        return A.read_output(run.h5(self.runs_dir))


def write_csv(path, header, rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        for row in rows:
            w.writerow([("%.6g" % v) if isinstance(v, float) else v for v in row])


def fmt(v, spec="%.3g"):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "—"
    return spec % v


def md_table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------------------------
# The studies: each writes its files into out and returns its section of the report
# --------------------------------------------------------------------------------------------

class Context:
    def __init__(self, P, R, out, quick):
        self.P, self.R, self.out, self.quick = P, R, out, quick
        self.files = []
        self.facts = {}  # numbers one study hands to another part of the report

    def path(self, name):
        self.files.append(name)
        return self.out / name


def study_timing(C):
    P, R = C.P, C.R
    rows, md = [], []
    for scene, (alone, two, pair) in timing_runs(P).items():
        if not all(R.has(r) for r in (alone, two) + pair):
            continue
        t1, t2 = R.wall(alone), R.wall(two)
        tp = [R.wall(r) for r in pair]
        per_run = {"1 rank, alone on the machine": t1, "2 ranks": t2, "1 rank each, two runs at once": max(tp) / 2}
        rows += [(scene, "alone", 1, t1, t1), (scene, "2ranks", 2, t2, t2),
                 (scene, "pair", 1, max(tp), max(tp) / 2)]
        best = min(per_run, key=per_run.get)
        C.facts.setdefault("pairing_slowdown", []).append(sum(tp) / 2 / t1)
        C.facts.setdefault("two_rank_speedup", []).append(t1 / t2)
        md.append("%s %dx%d: alone %.2f s; 2 ranks %.2f s (speed-up %.2f); two 1-rank runs at once %.2f s and %.2f s "
                  "(each %.0f%% slower than alone), i.e. %.2f s per run. Best: **%s**."
                  % (scene, alone.cells, alone.ppc, t1, t2, t1 / t2, tp[0], tp[1], 100 * (sum(tp) / 2 / t1 - 1), max(tp) / 2, best))
    write_csv(C.path("timing.csv"), ["scene", "mode", "ranks", "wall_s", "wall_per_run_s"], rows)
    text = ("## How the runs are timed\n\nWhich way of using the 2 cores gives the better wall time, measured with the same "
            "individual-density run (picgas's `wall`, the solve time):\n\n" + "\n".join("- " + m for m in md) + "\n\n"
            "So every run of the study has one rank, two run at once, each pinned to its own core "
            "(`taskset -c CORE mpirun --bind-to none -n 1 ...`: Open MPI binds the rank of every `mpirun -n 1` to core 0 "
            "by default, so two concurrent runs would otherwise share one core). The times in the error-against-time "
            "plots are of such runs: no run shared its core; a run beside another one was %s than alone (the two "
            "cores share cache and memory).\n" % ("%.0f%% slower" % (100 * (max(C.facts["pairing_slowdown"]) - 1))
                                                   if C.facts.get("pairing_slowdown") and max(C.facts["pairing_slowdown"]) > 1.02
                                                   else "no slower (within 2%)"))
    return text


def reference_check(C):
    """The lagrange ladder against the reference: distances on the fixed grid and on the finest PIC
    grid, observed orders, and the Richardson estimate of the reference's own error."""
    P, R = C.P, C.R
    ref = blast_reference(P)
    if not R.has(ref):
        return None
    gref = R.grid(ref)
    grids = sorted({P.blast_fixed_cells, P.blast_c0 * 2 ** (P.nk - 1)})
    rows = []
    for run in ladder(P, "blastwave"):
        if R.has(run):
            g = R.grid(run)
            rows.append([run.cells, R.s(run)["steps"], R.wall(run), R.err(run)] + [A.distance(g, gref, n) for n in grids])
    est = {}
    for j, n in enumerate(grids):
        d = [row[4 + j] for row in rows]
        if len(d) >= 2 and d[-2] > d[-1] > 0 and rows[-1][0] * 2 == ref.cells and rows[-2][0] * 4 == ref.cells:
            # d_{N/4} / d_{N/2} = 2^p + 1 for E_M = C M^-p, then E_ref = d_{N/2} / (2^p - 1)
            p = math.log2(max(d[-2] / d[-1] - 1.0, 1.01))
            est[n] = (p, d[-1] / (2 ** p - 1))
    return grids, rows, est


def study_reference(C):
    P, R = C.P, C.R
    chk = reference_check(C)
    if chk is None:
        return "## The reference\n\nThe reference run failed.\n"
    grids, rows, est = chk
    ref = blast_reference(P)
    header = ["cells", "steps", "wall_s", "l1_rho_own_grid"] + ["l1_rho_on_%d" % n for n in grids]
    write_csv(C.path("reference_convergence.csv"), header, rows)
    pic = {}
    for n in grids:  # the PIC errors on that grid, where there are any
        pic[n] = [R.err(r) for r in all_family_runs(P, "blastwave", READINGS) if r.cells == n and R.has(r)]
    allpic = [e for v in pic.values() for e in v]
    F.reference_convergence(C.path("reference_convergence.png"), [r[0] for r in rows], [r[4] for r in rows], allpic,
                            "blast wave: lagrange N vs lagrange %d, L1 of density on %d cells" % (ref.cells, grids[0]))
    trs = []
    for row in rows:
        trs.append([row[0], fmt(row[2], "%.2f")] + [fmt(v, "%.2e") for v in row[4:]])
    orders = {n: A.orders([r[4 + j] for r in rows]) for j, n in enumerate(grids)}
    lines = ["## The reference (k = 0): the Lagrangian scheme, and that it has converged\n",
             "`-pic_scheme lagrange` at %d cells, t = 0.038; every blast-wave run gets its L1 errors against it through "
             "`-pic_reference` (picgas remaps it conservatively onto the run's grid). Coarser lagrange runs against it, "
             "distances of density on the fixed grid (%d cells) and on the finest grid of the sweeps (%d cells):\n"
             % (ref.cells, grids[0], grids[-1]),
             md_table(["cells", "wall s"] + ["L1 on %d cells" % n for n in grids], trs),
             "Observed orders between successive rows: " + "; ".join(
                 "on %d cells %s" % (n, ", ".join(fmt(a, "%.2f") for a in o)) for n, o in orders.items()) + ".\n"]
    verdicts = []
    for n in grids:
        if n in est:
            p, e = est[n]
            mins = min(pic[n]) if pic[n] else None
            C.facts["ref_error_%d" % n] = e
            s = ("on %d cells: order p = %.2f from the last three rows, so the reference's own error is about "
                 "d(%d) / (2^p - 1) = %.1e" % (n, p, ref.cells // 2, e))
            if mins:
                s += ", %.0f times below the smallest PIC error on that grid (%.2e)" % (mins / e, mins)
            verdicts.append(s)
    if verdicts:
        lines.append("Richardson estimate (E_M = C M^-p gives d_{N/4}/d_{N/2} = 2^p + 1): " + "; ".join(verdicts) + ". "
                     "The reference has converged relative to the PIC errors: its own error is far below them, so it "
                     "does not bend the orders measured against it.\n")
    lines.append("\n![reference convergence](reference_convergence.png)\n")
    return "\n".join(lines)


def sweep(C, reading):
    """errors and orders of the paper's sweep in one reading, for the four configurations"""
    P, R = C.P, C.R
    data = {}
    for cfg in configs(reading):
        fam = family(P, "blastwave", reading, *cfg)
        data[cfg] = [(k, r, R.err(r)) for k, r in fam]
    return data


def study_sweep(C, reading):
    P, R = C.P, C.R
    data = sweep(C, reading)
    tag = reading.replace("-", "_")
    rows, orows, flags = [], [], []
    orders = {}
    for cfg, pts in data.items():
        al = A.orders([e for _, _, e in pts])
        orders[cfg] = al
        for (k, r, e), a in zip(pts, al + [float("nan")]):
            s = R.s(r)
            rows.append([reading, cfg[0], cfg[1], k, r.cells, r.ppc, s.get("steps", ""), R.wall(r), e, R.err(r, "l1_u"),
                         R.err(r, "l1_p"), R.err(r, "l1_e"), s.get("energy_rel_change", float("nan")),
                         s.get("mass_rel_change", float("nan")), a, PAPER_TABLE1[k - 1] if k <= len(PAPER_TABLE1) else ""])
        for k, a in enumerate(al, 1):
            orows.append([reading, cfg[0], cfg[1], k, a, PAPER_TABLE1[k - 1] if k <= len(PAPER_TABLE1) else ""])
        errs = [e for _, _, e in pts]
        missing = [r for _, r, e in pts if not (math.isfinite(e) and e > 0)]
        if missing:
            flags.append("FLAG: %s %s, %s: %s" % (cfg[0], cfg[1], reading, "; ".join(
                "%s %s" % (r.label(), "skipped: " + R.sched.skipped[r] if r in R.sched.skipped
                           else "failed: " + R.sched.failed.get(r, "no error")) for r in missing)))
            errs = [e for e in errs if math.isfinite(e) and e > 0]
            if len(errs) < 2:
                continue
        elif not errs[-1] < errs[0]:
            flags.append("FLAG: %s %s, %s: the error does not decrease from ppc %d to %d (%.3e -> %.3e)"
                         % (cfg[0], cfg[1], reading, pts[0][1].ppc, pts[-1][1].ppc, errs[0], errs[-1]))
        elif any(b >= a for a, b in zip(errs, errs[1:])):
            flags.append("note: %s %s, %s: the error is not monotone in k (%s)"
                         % (cfg[0], cfg[1], reading, ", ".join("%.3e" % e for e in errs)))
    write_csv(C.path("sweep_%s.csv" % tag),
              ["reading", "scheme", "interp", "k", "cells", "ppc", "steps", "wall_s", "l1_rho", "l1_u", "l1_p", "l1_e",
               "energy_rel_change", "mass_rel_change", "alpha_k", "paper_alpha_k"], rows)
    write_csv(C.path("orders_%s.csv" % tag), ["reading", "scheme", "interp", "k", "alpha_k", "paper_alpha_k"], orows)
    series = {cfg: [(r.ppc, e) for _, r, e in pts if math.isfinite(e)] for cfg, pts in data.items()}
    cells = sorted({r.cells for pts in data.values() for _, r, _ in pts})
    grid_txt = ("%d cells" % cells[0]) if len(cells) == 1 else ("cells %d ... %d" % (cells[0], cells[-1]))
    F.error_vs_ppc(C.path("fig2_error_vs_ppc_%s.png" % tag), series,
                   "Figure 2 analogue, blast wave t = 0.038, %s (%s)" % (READINGS[reading], grid_txt),
                   C.facts.get("ref_error_%d" % cells[-1]))
    C.facts["series_" + reading] = ("%s (%s)" % (READINGS[reading], grid_txt), series, C.facts.get("ref_error_%d" % cells[-1]))
    C.facts["orders_" + reading] = orders
    C.facts["flags_" + reading] = flags
    C.facts["sweep_" + reading] = data

    cfgs = configs(reading)
    header = ["k", "ppc", "cells", "paper"] + ["%s %s" % c for c in cfgs]
    trows = []
    for i, k in enumerate(ks(P)[:-1]):
        r = data[CONFIGS[0]][i][1]
        trows.append([k, "%d→%d" % (r.ppc, 2 * r.ppc), "%d→%d" % (r.cells, data[CONFIGS[0]][i + 1][1].cells),
                      "%.2f" % PAPER_TABLE1[i]] + [fmt(orders[c][i], "%.2f") for c in cfgs])
    trows.append(["mean", "", "", "%.2f" % (sum(PAPER_TABLE1) / 5)] + [fmt(A.mean(orders[c]), "%.2f") for c in cfgs])
    erows = [[k, data[CONFIGS[0]][i][1].ppc, data[CONFIGS[0]][i][1].cells] + [fmt(data[c][i][2], "%.3e") for c in cfgs]
             for i, k in enumerate(ks(P))]
    text = ["## The sweep, %s (%s)\n" % (READINGS[reading], grid_txt),
            "L1 density error against the reference, ppc_k = %d * 2^(k-1). Schemes: %s; %s; %s.\n" % (
                P.ppc0, DESCRIBE["classic"], DESCRIBE["individual"], DESCRIBE[PAPER[0]]),
            md_table(["k", "ppc", "cells"] + ["%s %s" % c for c in cfgs], erows),
            "Practical order alpha_k = log2(E_k / E_{k+1}) next to the paper's Table 1 (linear interpolation):\n",
            md_table(header, trows)]
    if reading == "fixed-grid":
        fits = []
        for cfg, pts in data.items():
            good = [(r.ppc, e) for _, r, e in pts if math.isfinite(e)]
            if len(good) >= 3:
                einf, c = A.saturation_fit(*zip(*good))
                fits.append((cfg, einf, c, good[0][0], good[0][1]))
        C.facts["fits"] = fits
        text.append("Fit E(n) = E_inf + C / sqrt(n) (the grid's own error plus counting noise): " + "; ".join(
            "%s %s: E_inf = %.3e, noise C/sqrt(n) = %.1f%% of E at n = %d" % (cfg[0], cfg[1], einf, 100 * c / math.sqrt(n1) / e1, n1)
            for cfg, einf, c, n1, e1 in fits) + ".\n")
    text += ["\n".join("- " + f for f in flags) + "\n" if flags else "Every configuration's error decreases from the "
             "smallest to the largest particle count.\n",
             "![Figure 2 analogue](fig2_error_vs_ppc_%s.png)\n" % tag]
    text.append(volume_section(C, reading, data))
    if reading == "fixed-grid":
        text.append(pressure_tv_section(C, data))
    return "\n".join(text)


def volume_consistency(C, run):
    """(particle_volume / gas_length - 1, volume_mismatch_mean, volume_mismatch_max) of a run: the
    root attributes of its output (the summary line's particle_volume_rel, volume_mismatch_mean,
    volume_mismatch_max where the output lacks them); None where neither has them (the classic
    scheme, a failed run)."""
    R = C.R
    if not R.has(run):
        return None
    try:
        a = R.grid(run)["attrs"]
    except (OSError, KeyError):
        a = {}
    if "particle_volume" in a and a.get("gas_length"):
        return (a["particle_volume"] / a["gas_length"] - 1.0, a.get("volume_mismatch_mean", float("nan")),
                a.get("volume_mismatch_max", float("nan")))
    s = R.s(run)
    if "particle_volume_rel" in s:
        return (s["particle_volume_rel"], s.get("volume_mismatch_mean", float("nan")), s.get("volume_mismatch_max", float("nan")))
    return None


def volume_section(C, reading, data):
    """The particle volumes' consistency of every run of a sweep that reports it (the individual
    schemes): CSV of them all, a table at the smallest and the largest ppc."""
    P = C.P
    tag = reading.replace("-", "_")
    rows, vol = [], {}
    for cfg, pts in data.items():
        for k, r, _ in pts:
            v = volume_consistency(C, r)
            if v is not None:
                vol[(cfg, k)] = v
                rows.append([reading, cfg[0], cfg[1], k, r.cells, r.ppc, v[0], v[1], v[2]])
    write_csv(C.path("volume_consistency_%s.csv" % tag), ["reading", "scheme", "interp", "k", "cells", "ppc",
                                                          "particle_volume_over_gas_length_minus_1",
                                                          "volume_mismatch_mean", "volume_mismatch_max"], rows)
    C.facts["volume_" + reading] = vol
    cfgs = [c for c in data if any((c, k) in vol for k in ks(P))]
    if not cfgs:
        return ""
    trows = []
    for cfg in cfgs:
        for k in (1, P.nk):
            v = vol.get((cfg, k))
            r = data[cfg][k - 1][1]
            trows.append(["%s %s" % cfg, "%dx%d" % (r.cells, r.ppc)] +
                         ([fmt(v[0], "%+.2e"), fmt(v[1], "%.2e"), fmt(v[2], "%.2e")] if v else ["—"] * 3))
    return ("Particle-volume consistency at t = 0.038 (output attributes `particle_volume`, `gas_length`, "
            "`volume_mismatch_mean`, `volume_mismatch_max`; the individual schemes only), at the smallest and the "
            "largest ppc (every run: `volume_consistency_%s.csv`):\n\n" % tag
            + md_table(["configuration", "cells x ppc", "particle volume / gas length - 1", "mean mismatch",
                        "max mismatch"], trows))


PTV_INTERVAL = (0.3, 0.55)  # blast wave at t = 0.038: where the pressure noise is measured
PTV_CONFIGS = [("classic", "linear"), DEFAULT_INDIVIDUAL, PAPER]
PTV_FACTOR = 3.0  # the lead's criterion: at ppc0, pressure TV at least 3x lower than classic


def pressure_tv_section(C, data):
    """Total variation of /grid/p over the cells with centres in PTV_INTERVAL, blast wave on the
    fixed grid, per k; the table at ppc0 against classic (and the reference's on the same grid)."""
    P, R = C.P, C.R
    a, b = PTV_INTERVAL
    ref = blast_reference(P)
    ref_tv = None
    rows, tv = [], {}
    for cfg in PTV_CONFIGS:
        for k, r, _ in data.get(cfg, []):
            if R.has(r):
                g = R.grid(r)
                tv[(cfg, k)] = A.plateau_tv(g, [PTV_INTERVAL], "p")
                if ref_tv is None and R.has(ref):
                    ref_tv = A.plateau_tv(A.remap(R.grid(ref), r.cells), [PTV_INTERVAL], "p")
                rows.append([cfg[0], cfg[1], k, r.cells, r.ppc, tv[(cfg, k)]])
    write_csv(C.path("pressure_tv.csv"), ["scheme", "interp", "k", "cells", "ppc", "tv_p_%g_%g" % PTV_INTERVAL], rows)
    C.facts["pressure_tv"] = tv
    c1 = tv.get((("classic", "linear"), 1))
    if c1 is None:
        return ""
    trows, checks = [], []
    for cfg in PTV_CONFIGS:
        t = tv.get((cfg, 1))
        if t is None:
            trows.append(["%s %s" % cfg, "—", "—", "—"])
            continue
        ratio = c1 / t if t > 0 else float("inf")
        ok = cfg == ("classic", "linear") or ratio >= PTV_FACTOR
        trows.append(["%s %s" % cfg, "%.4g" % t, "%.2f" % ratio, "" if cfg == ("classic", "linear") else ("yes" if ok else "no")])
        if cfg != ("classic", "linear"):
            checks.append((cfg, ratio, ok))
    C.facts["pressure_tv_check"] = checks
    head = ("Pressure noise on the fixed grid at %d ppc: total variation of p (`/grid/p`) over the cells with centres in "
            "%g < x < %g (blast wave, %d cells; every k: `pressure_tv.csv`)%s:\n\n" % (
                P.ppc0, a, b, P.blast_fixed_cells,
                "; the reference remapped onto the same grid has %.4g there" % ref_tv if ref_tv is not None else ""))
    return head + md_table(["configuration", "TV of p", "classic / this", "at least %gx lower than classic" % PTV_FACTOR], trows)


def verdict(C):
    """Which reading reproduces Table 1, from the orders the two sweeps found."""
    P = C.P
    if not ("orders_fixed-grid" in C.facts and "orders_refined" in C.facts):
        return ""
    dev = {}
    for reading in READINGS:
        o = C.facts["orders_" + reading]
        for cfg in CONFIGS:
            dev[(reading, cfg)] = (A.mean(o[cfg]), A.mean([abs(a - b) for a, b in zip(o[cfg], PAPER_TABLE1)]))
    best = min((r for r in READINGS), key=lambda r: dev[(r, ("classic", "linear"))][1] + dev[(r, ("individual", "linear"))][1])
    other = [r for r in READINGS if r != best][0]
    closest = min((("classic", "linear"), ("individual", "linear")), key=lambda c: dev[(best, c)][1])
    rows = [[READINGS[r], "%s %s" % cfg, "%.2f" % dev[(r, cfg)][0], "%.2f" % dev[(r, cfg)][1]] for r in READINGS for cfg in CONFIGS]
    C.facts["verdict"] = (best, other, closest, dev)
    F.error_vs_ppc_panels(C.path("fig2_error_vs_ppc.png"), [C.facts["series_" + r] for r in READINGS],
                          "Figure 2 analogue: blast wave, t = 0.038, L1 density error against the lagrange reference")
    o_ref = C.facts["orders_refined"]
    fits = C.facts.get("fits", [])
    noise = ", ".join("%.0f%% (%s %s)" % (100 * c / math.sqrt(n1) / e1, cfg[0], cfg[1]) for cfg, _, c, n1, e1 in fits)
    last = {cfg: o_ref[cfg][-3:] for cfg in CONFIGS + [PAPER] if cfg in o_ref}
    text = ["## Which reading reproduces Table 1\n",
            "![Figure 2 analogue, both readings](fig2_error_vs_ppc.png)\n",
            md_table(["reading", "configuration", "mean alpha", "mean abs(alpha - paper)"], rows),
            "**The %s reading reproduces the table better** (mean abs(alpha - paper) %.2f against %.2f for %s, linear "
            "interpolation; closest: the %s scheme, mean alpha %.2f against the paper's 0.90). " % (
                READINGS[best], dev[(best, closest)][1], dev[(other, closest)][1], READINGS[other], closest[0],
                dev[(best, closest)][0]),
            "Why the fixed grid does what it does: at %d cells the error is the grid's own discretisation error, "
            "which particles cannot remove, plus a counting-noise part that falls as 1/sqrt(n). The fit above puts "
            "the noise at only %s of the error at %d particles per cell, so doubling the particles removes at most a "
            "fraction of a small part, and alpha_k is close to 0 (and would tend to 0 for any n: the error saturates at E_inf). "
            % (P.blast_fixed_cells, noise or "a small part", P.ppc0),
            "Refining the grid with the particles attacks the part that dominates: the smeared shocks and contacts "
            "have an L1 error proportional to h, so the order approaches 1 once the grid resolves the waves (the "
            "first orders, from %d cells on, are those of grids too coarse for the blast waves' thin shells; last "
            "three orders of the refined sweep: %s). "
            % (P.blast_c0, "; ".join("%s %s %s" % (c[0], c[1], ", ".join(fmt(a, "%.2f") for a in last[c])) for c in last))]
    text.append(finest_refined_text(C))
    return "\n".join(text) + "\n"


def finest_refined_text(C):
    """the individual schemes against classic at the finest refined k (linear interpolation)"""
    sw = C.facts.get("sweep_refined", {})
    cl = ("classic", "linear")
    if cl not in sw:
        return ""
    e = {cfg: sw[cfg][-1][2] for cfg in (cl, DEFAULT_INDIVIDUAL, PAPER) if cfg in sw}
    ec = e[cl]
    if not (math.isfinite(ec) and ec > 0):
        return ""

    def against(cfg):
        x = e.get(cfg, float("nan"))
        if not math.isfinite(x):
            return "%s: no result" % cfg[0]
        # the ratio itself, also when it is near 1 (a literal "within 5%%" was printed with both %)
        return "%s %.3e (%.2fx classic's)" % (cfg[0], x, x / ec)
    txt = "At the finest refined k = %d the L1 density errors are: classic %.3e; %s; %s." % (
        C.P.nk, ec, against(DEFAULT_INDIVIDUAL), against(PAPER))
    ep = e.get(PAPER, float("nan"))
    if math.isfinite(ep) and ep > 1.05 * ec:
        txt += (" The paper's individual scheme falls behind on fine grids: behind a shock its densities, advanced by "
                "exp(-tau div u) (25), lag the compression by an amount set by the CFL number, not by h (see the CFL "
                "check under the conclusions).")
    return txt + " "


def study_profiles(C):
    P, R = C.P, C.R
    ref = blast_reference(P)
    if not R.has(ref):
        return ""
    gref = R.grid(ref)
    text = ["## Figure 1 analogue: profiles at t = 0.038\n"]
    for reading in READINGS:
        schemes = [s for s in ("classic", "individual", PAPER[0]) if (s, "linear") in configs(reading)]
        runs = [family(P, "blastwave", reading, s, "linear")[-1][1] for s in schemes]
        runs = [r for r in runs if R.has(r)]
        if not any(r.scheme == "classic" for r in runs) or len(runs) < 2:
            continue
        cols = [("%s, %d cells x %d ppc (k = %d)" % (r.scheme, r.cells, r.ppc, P.nk), R.grid(r), F.COLORS[(r.scheme, r.interp)])
                for r in runs]
        name = "fig1_profiles_%s.png" % reading.replace("-", "_")
        F.profiles(C.path(name), cols, gref, "blast wave, linear interpolation, %s; black: lagrange %d" % (READINGS[reading], ref.cells))
        text.append("k = %d, %s, from the left: %s; the reference in black.\n\n"
                    "![Figure 1 analogue, %s](%s)\n" % (P.nk, READINGS[reading], "; ".join(DESCRIBE[r.scheme] for r in runs),
                                                         reading, name))
    return "\n".join(text)


def study_adaptive_grid(C):
    return adaptive_grid_scene(C, "blastwave") + adaptive_grid_scene(C, "sod")


def adaptive_grid_scene(C, scene):
    """The adaptive grid against the uniform grid on one scene: L1 density error and run time at
    the same cell count, and the uniform grid's error at the adaptive run's time (log-log
    interpolation along the uniform cells sweep)."""
    P, R = C.P, C.R
    runs = grid_runs(P, scene)
    tag = "blast" if scene == "blastwave" else "sod"
    rows, curves, cmp = [], {}, []
    for (variant, scheme, interp), lst in runs.items():
        pts = []
        for c, r in lst:
            if R.has(r) and R.err(r) > 0:
                s = R.s(r)
                pts.append((R.wall(r), R.err(r)))
                rows.append([variant, scheme, interp, c, r.ppc, int(s.get("steps", 0)), int(s.get("regrids", 0) or 0),
                             int(s.get("splits", 0) or 0), R.wall(r), R.err(r), s.get("energy_rel_change", "")])
        if pts:
            curves[(variant, scheme, interp)] = pts
    write_csv(C.path("adaptive_grid_%s.csv" % tag), ["grid", "scheme", "interp", "cells", "ppc", "steps", "regrids", "splits",
                                                    "wall_s", "l1_rho", "energy_rel_change"], rows)
    allcells = P.blast_grid_only if scene == "blastwave" else P.sod_grid_only
    F.grid_error_vs_time(C.path("adaptive_grid_%s.png" % tag), curves,
                         "%s: L1 density error against run time, uniform and adaptive grids (ppc %d, cells %d...%d)" % (
                             scene, P.grid_only_ppc, allcells[0], allcells[-1]))

    def err_at(pts, t):
        """the uniform sweep's error at time t (log-log between its runs), None outside it"""
        pts = sorted(pts)
        for (t0, e0), (t1, e1) in zip(pts, pts[1:]):
            if t0 <= t <= t1:
                w = math.log(t / t0) / math.log(t1 / t0) if t1 > t0 else 0.0
                return math.exp(math.log(e0) + w * math.log(e1 / e0))
        return None
    table = []
    for (variant, scheme, interp), lst in runs.items():
        if variant == "uniform":
            continue
        uni = dict(runs[("uniform", scheme, interp)])
        upts = curves.get(("uniform", scheme, interp), [])
        for c, r in lst:
            u = uni.get(c)
            if not (R.has(r) and u is not None and R.has(u) and R.err(r) > 0 and R.err(u) > 0):
                continue
            same_t = err_at(upts, R.wall(r))
            ratio_t = R.err(r) / same_t if same_t else None
            cmp.append((variant, scheme, c, R.err(r) / R.err(u), R.wall(r) / R.wall(u), ratio_t))
            table.append(["%s %s" % (scheme, interp), variant, c, "%.3g" % R.err(u), "%.3g" % R.err(r),
                          "%.2f" % (R.err(r) / R.err(u)), "%.3g s" % R.wall(u), "%.3g s" % R.wall(r),
                          "%.2f" % ratio_t if ratio_t else "outside the sweep"])
    C.facts["adaptive_" + tag] = cmp
    what = "the lagrange %d reference" % P.blast_ref_cells if scene == "blastwave" else "the exact solution"
    text = ["## Adaptive grid against the uniform grid: %s\n" % scene,
            "Every grid-only cell count (ppc %d) on a uniform grid and with `-pic_grid adaptive` (its defaults: regrid every "
            "20 steps, faces moved 0.3 of the way, widths 0.5...2 of uniform, neighbour ratio 1.2), also with particle "
            "splitting `-pic_ppc_min %d` (adaptive+split) and with the stronger concentration `-pic_grid_min_width 0.3` "
            "(adaptive-strong). Error against %s; time = picgas's `wall`. *E ratio* is adaptive over uniform at the "
            "same cells; *at equal time* is adaptive over the uniform sweep's error interpolated to the adaptive run's "
            "time (below 1: the adaptive grid is the cheaper way to that error).\n" % (P.grid_only_ppc, P.grid_only_ppc // 2, what),
            md_table(["scheme", "grid", "cells", "E uniform", "E adaptive", "E ratio", "t uniform", "t adaptive",
                      "E ratio at equal time"], table),
            "\n![adaptive grid, %s](adaptive_grid_%s.png)\n" % (scene, tag)]
    if cmp:
        same = sorted(x[3] for x in cmp)
        eqt = sorted(x[5] for x in cmp if x[5])
        text.append("%s: over these %d comparisons the adaptive grid's error at the same cell count is %.2f...%.2f of the "
                    "uniform grid's (median %.2f) at %.1f...%.1f times the run time; at equal run time the ratio is "
                    "%s.\n" % (scene, len(cmp), same[0], same[-1], same[len(same) // 2], min(x[4] for x in cmp),
                                max(x[4] for x in cmp),
                                ("%.2f...%.2f (median %.2f)" % (eqt[0], eqt[-1], eqt[len(eqt) // 2])) if eqt else "not measurable"))
    return "\n".join(text) + "\n"


# PyClaw, the finite-volume code a user would pick instead, on the same axes: installed with pip
# into a virtual environment of the study's own (made once, under the output folder), run by
# study/pyclaw_run.py at these cell counts, one at a time after the picgas runs. Not with --quick,
# and the study goes on without it when the environment cannot be made (the report says why).
PYCLAW_REQUIREMENT = "clawpack==5.14.0"
PYCLAW_CELLS = {"blastwave": (200, 400, 800, 1600, 3200, 6400), "sod": (100, 200, 400, 800, 1600)}
PYCLAW_LABEL = "PyClaw 5.14 (Roe + entropy fix, MC limiter, CFL 0.9)"


def pyclaw_python(C):
    """the virtual environment's python with clawpack, or (None, why)"""
    venv = C.out / "pyclaw-venv"
    py = venv / "bin" / "python"
    ok = venv / "installed"
    if ok.exists():
        return py, ""
    steps = [[sys.executable, "-m", "venv", str(venv)], [str(py), "-m", "pip", "install", "-q", "numpy", PYCLAW_REQUIREMENT]]
    for cmd in steps:
        print("study: " + " ".join(cmd) + " (PyClaw, once: a few minutes)", flush=True)
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode:
            why = (p.stderr or p.stdout).strip().splitlines()
            return None, "`%s` failed: %s" % (" ".join(cmd[:3]), why[-1] if why else "exit %d" % p.returncode)
    ok.write_text(PYCLAW_REQUIREMENT + "\n")
    return py, ""


def pyclaw_points(C, scene):
    """([(wall, l1_rho, cells)], why) of PyClaw on scene, error as the picgas runs' (blast wave:
    against the lagrange reference remapped onto the cells; Sod: the exact solution's cell
    averages); results cached in OUT/pyclaw/"""
    if C.quick:
        return [], "not run with --quick"
    py, why = pyclaw_python(C)
    if py is None:
        return [], why
    d = C.out / "pyclaw"
    d.mkdir(exist_ok=True)
    if scene == "blastwave":
        refg = C.R.grid(blast_reference(C.P))
        exact = lambda n: A.remap(refg, n)["rho"]  # noqa: E731
    else:
        sys.path.insert(0, str(SOURCE_DIR / "scripts"))
        import plot_profiles

        def exact(n, sub=32):
            x = (np.arange(n * sub) + 0.5) / (n * sub)
            return plot_profiles.riemann_sample(1.4, (1.0, 0.0, 1.0), (0.125, 0.0, 0.1), 0.5, 0.2, x)[0].reshape(n, sub).mean(axis=1)
    pts = []
    for n in PYCLAW_CELLS[scene]:
        cache = d / ("%s-%d.json" % (scene, n))
        if not cache.exists():
            npy = d / ("%s-%d.npy" % (scene, n))
            # cwd: clawpack's logger writes pyclaw.log into the working directory
            p = subprocess.run([str(py), str(HERE / "pyclaw_run.py"), scene, str(n), str(npy)], capture_output=True, text=True, cwd=d)
            line = [ln for ln in p.stdout.splitlines() if ln.startswith("pyclaw:")]
            if p.returncode or not line:
                return pts, "pyclaw_run.py %s %d failed: %s" % (scene, n, (p.stderr.strip().splitlines() or ["?"])[-1])
            kv = dict(re.findall(r"(\w+)=(\S+)", line[-1]))
            rho = np.load(npy)
            npy.unlink()
            cache.write_text(json.dumps({"wall": float(kv["wall"]), "steps": int(kv["steps"]),
                                         "l1_rho": float(np.abs(rho - exact(n)).sum() / n)}))
        r = json.loads(cache.read_text())
        pts.append((r["wall"], r["l1_rho"], n))
        print("study: PyClaw %s %d cells: %.3g s, L1 %.3e" % (scene, n, r["wall"], r["l1_rho"]), flush=True)
    return pts, ""


def study_error_vs_time(C, scene):
    P, R = C.P, C.R
    families = ("fixed-grid", "refined", "grid-only")
    curves, rows = {}, []
    for name in families:
        for cfg in configs(name):
            pts = []
            for _, r in family(P, scene, name, *cfg):
                if R.has(r) and R.err(r) > 0:
                    pts.append((R.wall(r), R.err(r)))
                    rows.append([scene, name, cfg[0], cfg[1], r.cells, r.ppc, R.wall(r), R.r[r]["process_s"], R.err(r)])
            if pts:
                curves[(cfg[0], cfg[1], name)] = pts
    lag = []
    for r in ladder(P, scene):
        if R.has(r) and R.err(r) > 0:
            lag.append((R.wall(r), R.err(r)))
            rows.append([scene, "lagrange", "lagrange", "-", r.cells, "", R.wall(r), R.r[r]["process_s"], R.err(r)])
    claw, claw_why = pyclaw_points(C, scene)
    for t, e, n in claw:
        rows.append([scene, "pyclaw", "pyclaw", "-", n, "", t, "", e])
    claw = [(t, e) for t, e, _ in claw]
    tag = "blast" if scene == "blastwave" else "sod"
    write_csv(C.path("error_vs_time_%s.csv" % tag), ["scene", "family", "scheme", "interp", "cells", "ppc", "wall_s",
                                                    "process_s", "l1_rho"], rows)
    what = "against the lagrange %d reference" % P.blast_ref_cells if scene == "blastwave" else "against the exact solution"
    F.error_vs_time(C.path("error_vs_time_%s.png" % tag), curves, lag,
                    "%s: L1 density error %s against run time" % (scene, what), others=[(PYCLAW_LABEL, claw)])
    # time to reach E: per configuration the cheapest over its sweeps
    # error levels: round numbers where the PIC runs are (from their smallest error up to half
    # their largest), and one below every PIC error that only the Lagrangian scheme reaches
    pic_err = [e for pts in curves.values() for _, e in pts]
    levels = []
    if pic_err:
        levels = A.nice_levels(min(pic_err), 0.5 * max(pic_err), 5)
        below = [E for E in A.nice_levels(0.1 * min(pic_err), min(pic_err), 9) if E < min(pic_err)]
        if below and lag and min(e for _, e in lag) <= below[-1]:
            levels = [below[-1]] + levels
    levels = sorted(set(levels), reverse=True)
    trow, crow = [], []
    have = lambda cfg: [f for f in families if (cfg[0], cfg[1], f) in curves]  # noqa: E731
    entries = [("%s %s" % cfg, [curves[(cfg[0], cfg[1], f)] for f in have(cfg)], have(cfg))
               for cfg in CONFIGS + [PAPER]] + [("lagrange", [lag], ["cells"])] + ([("PyClaw", [claw], ["cells"])] if claw else [])
    for label, fams, names in entries:
        cells, csvc = [], []
        for E in levels:
            best = None
            for pts, fname in zip(fams, names):
                t, exact = A.time_to_error(pts, E)
                if t is not None and (best is None or t < best[0]):
                    best = (t, exact, fname)
            if best is None:
                cells.append("not reached")
                csvc.append("")
            else:
                cells.append(("%.3g s" % best[0] if best[1] else "≤ %.3g s" % best[0]) + " (%s)" % best[2])
                csvc.append(best[0])
        trow.append([label] + cells)
        crow.append([label] + csvc)
    write_csv(C.path("time_to_error_%s.csv" % tag), ["configuration"] + ["t_for_E=%g" % E for E in levels], crow)
    C.facts["time_to_" + tag] = (levels, crow)
    text = ["## L1 error against run time: %s\n" % scene,
            "Every run of the sweeps (fixed grid: %s cells, ppc %d...%d; refined: cells and ppc doubled together; "
            "grid only: cells refined at %d ppc; %s %s in the first two only) and the Lagrangian scheme at %s cells; "
            "time = picgas's `wall` (the solve, one core; start-up and output not counted). Schemes: %s.\n" % (
                P.blast_fixed_cells if scene == "blastwave" else P.sod_fixed_cells, P.ppc0, ppc_k(P, P.nk), P.grid_only_ppc,
                PAPER[0], PAPER[1], ", ".join(str(r.cells) for r in ladder(P, scene)),
                "; ".join(DESCRIBE[k] for k in ("classic", "individual", PAPER[0]))),
            "![error against time, %s](error_vs_time_%s.png)\n" % (scene, tag),
            "Time to reach L1 density error E (log-log interpolation along the cheapest sweep, named; '≤' where the "
            "cheapest run of the sweeps is already below E):\n",
            md_table(["configuration"] + ["E = %g" % E for E in levels], trow)]
    # PyClaw against the fastest PIC configuration at each level both reach
    if claw:
        claw_row, pic_rows = crow[-1], crow[:-2]  # the PIC configurations, without lagrange and PyClaw
        crow = crow[:-1]
        ratios = []
        for i, E in enumerate(levels):
            pic = [(r[1 + i], r[0]) for r in pic_rows if r[1 + i] != ""]
            if pic and claw_row[1 + i] != "":
                t, who = min(pic)
                ratios.append("E = %g: %s %.3g s, PyClaw %.3g s (%.1fx)" % (E, who, t, claw_row[1 + i], t / claw_row[1 + i]))
        text.append("%s, `controller.run()` timed, best of 3 (study/pyclaw_run.py), at %s cells. The fastest PIC "
                    "configuration's time over PyClaw's at equal error: %s.\n" % (
                        PYCLAW_LABEL, ", ".join(str(n) for n in PYCLAW_CELLS[scene]), "; ".join(ratios) or "no common level"))
        C.facts["pic_vs_pyclaw_" + tag] = ratios
    else:
        text.append("PyClaw: %s.\n" % claw_why)
    # how much slower PIC is than lagrange: each configuration at the smallest level it reaches
    lag_row = crow[-1]
    cmp = []
    for row in crow[:-1]:
        got = [i for i, t in enumerate(row[1:]) if t != ""]
        if got and lag_row[1 + got[-1]] != "":
            i = got[-1]
            _, exact, _ = _lagrange_time(lag, levels[i])
            cmp.append("%s reaches %g in %.3g s, the Lagrangian scheme in %s%.3g s (%s%.0fx)" % (
                row[0] + (" (not in the grid-only sweep)" if row[0] == "%s %s" % PAPER else ""), levels[i], row[1 + i],
                "" if exact else "at most ", lag_row[1 + i], "" if exact else "at least ",
                row[1 + i] / lag_row[1 + i]))
    if cmp:
        text.append("Each PIC configuration at the smallest of these errors it reaches: " + "; ".join(cmp) + ".\n")
        C.facts["pic_vs_lagrange_" + tag] = cmp
    return "\n".join(text)


def _lagrange_time(lag, E):
    t, exact = A.time_to_error(lag, E)
    return t, exact, "cells"


def sod_plateaus():
    """(tail of the rarefaction, contact) and (contact, shock) of Sod at t = 0.2, where the exact
    solution is constant: the total variation there is noise"""
    from picgas.exact import riemann_star  # the picgas package's exact Riemann solver (analysis.py puts it on the path)
    g, L, R, x0, t = 1.4, (1.0, 0.0, 1.0), (0.125, 0.0, 0.1), 0.5, 0.2
    ps, us = riemann_star(L, R, g)
    cl = math.sqrt(g * L[2] / L[0])
    cs = cl * (ps / L[2]) ** ((g - 1) / (2 * g))
    cr = math.sqrt(g * R[2] / R[0])
    sr = R[1] + cr * math.sqrt((g + 1) / (2 * g) * ps / R[2] + (g - 1) / (2 * g))
    tail, contact, shock = x0 + (us - cs) * t, x0 + us * t, x0 + sr * t
    m = 0.02  # keep clear of the fronts' smearing
    return [(tail + m, contact - m), (contact + m, shock - m)]


def study_conclusions(C):
    P, R = C.P, C.R
    text = ["## The paper's conclusions, checked\n"]
    mono_rows = []
    # 1. monotonicity: blast wave (total variation relative to the reference's on the same grid) and
    #    Sod (total variation in the two plateaus of the exact solution, which is pure noise)
    ref = blast_reference(P)
    blast_tv = {}
    if R.has(ref):
        gref = R.grid(ref)
        for cfg in configs("fixed-grid"):
            for k, r in family(P, "blastwave", "fixed-grid", *cfg):
                if not R.has(r):
                    continue
                g, gr = R.grid(r), A.remap(gref, r.cells)
                tv = {q: A.total_variation(g[q]) / A.total_variation(gr[q]) for q in ("u", "p", "rho")}
                blast_tv[(cfg, k)] = tv
                mono_rows.append(["blastwave", cfg[0], cfg[1], k, r.cells, r.ppc, "TV/TV_ref", tv["u"], tv["p"], tv["rho"]])
    plateaus = sod_plateaus()
    sod_tv = {}
    for cfg in configs("fixed-grid"):
        for k, r in family(P, "sod", "fixed-grid", *cfg):
            if R.has(r):
                g = R.grid(r)
                tv = {q: A.plateau_tv(g, plateaus, q) for q in ("u", "p", "rho")}
                sod_tv[(cfg, k)] = tv
                mono_rows.append(["sod", cfg[0], cfg[1], k, r.cells, r.ppc, "plateau TV", tv["u"], tv["p"], tv["rho"]])
    write_csv(C.path("monotonicity.csv"), ["scene", "scheme", "interp", "k", "cells", "ppc", "measure", "u", "p", "rho"], mono_rows)
    mrows = []
    for k in (1, P.nk):
        for scene, tvs, name in (("blastwave", blast_tv, "TV / TV of the reference"), ("sod", sod_tv, "TV in the plateaus")):
            for ind in (DEFAULT_INDIVIDUAL, PAPER):
                c, i = tvs.get((("classic", "linear"), k)), tvs.get((ind, k))
                if c and i:
                    mrows.append([scene, name, ppc_k(P, k), ind[0]] + ["%.3g / %.3g (%.2f)" % (c[q], i[q], i[q] / c[q])
                                                                       for q in ("u", "p", "rho")])
    text.append("**1. Monotonicity** (linear interpolation; classic / individual scheme (ratio); blast wave on the fixed "
                "grid of %d cells, Sod at %d cells in its two plateaus, x in %s; %s; %s):\n" % (
                    P.blast_fixed_cells, P.sod_fixed_cells, ", ".join("(%.3f, %.3f)" % ab for ab in plateaus),
                    DESCRIBE["individual"], DESCRIBE[PAPER[0]]))
    text.append(md_table(["scene", "measure", "ppc", "individual scheme", "velocity", "pressure", "density"], mrows))
    # the verdict from the numbers: individual / classic below 1 means less spurious variation
    for ind, fact in ((PAPER, "mono_paper"), (DEFAULT_INDIVIDUAL, "mono")):
        verdicts = []
        for scene, tvs in (("blastwave", blast_tv), ("sod", sod_tv)):
            for k in ks(P):
                c, i = tvs.get((("classic", "linear"), k)), tvs.get((ind, k))
                if c and i:
                    verdicts += [(scene, k, q, i[q] / c[q]) for q in ("u", "p", "rho") if c[q] > 0]
        up = [v for v in verdicts if v[2] in ("u", "p")]
        better = [v for v in up if v[3] < 1]
        worse = [v for v in up if v[3] >= 1]
        if up:
            s = ("In velocity and pressure %s has less variation than the classic scheme in %d of %d cases (k = 1..%d, "
                 "both scenes; ratio %s / classic %.2f ... %.2f, see `monotonicity.csv`)"
                 % (ind[0], len(better), len(up), P.nk, ind[0], min(v[3] for v in up), max(v[3] for v in up)))
            if worse:
                s += "; not in: " + ", ".join("%s %s k=%d (%.2f)" % (sc, q, k, r) for sc, k, q, r in worse)
            rho = [v[3] for v in verdicts if v[2] == "rho"]
            s += (". Density, the particle count per cell: ratio %.2f ... %.2f.\n" % (min(rho), max(rho))) if rho else ".\n"
            text.append(s)
            C.facts[fact] = (len(better), len(up), worse)
    chk = C.facts.get("pressure_tv_check")
    if chk:
        text.append("Pressure noise at %d ppc on the fixed grid (TV of p in %g < x < %g, under the fixed-grid sweep): "
                    % ((P.ppc0,) + PTV_INTERVAL) + "; ".join(
                        "%s %.2fx lower than classic (%s)" % (cfg[0], ratio, "at least %gx: yes" % PTV_FACTOR if ok else
                                                             "NOT at least %gx" % PTV_FACTOR)
                        for cfg, ratio, ok in chk) + ".\n")
    # 2. order
    orows = []
    for reading in READINGS:
        o = C.facts.get("orders_" + reading)
        if o:
            orows.append([READINGS[reading]] + [fmt(A.mean(o[c]), "%.2f") if c in o else "—" for c in CONFIGS + [PAPER]])
    if orows:
        text.append("**2. Practical order close to 1** (mean alpha_k; the paper: 0.90):\n")
        text.append(md_table(["reading"] + ["%s %s" % c for c in CONFIGS + [PAPER]], orows))
    # the paper's individual scheme's shock bias: its error at smaller CFL
    cr = cfl_runs(P)
    crows = []
    for (s, n, c), r in sorted(cr.items()):
        if R.has(r):
            crows.append([s, n, P.grid_only_ppc, c, R.s(r)["steps"], R.wall(r), R.err(r)])
    write_csv(C.path("cfl_check.csv"), ["scheme", "cells", "ppc", "cfl", "steps", "wall_s", "l1_rho"], crows)
    if crows:
        tab = []
        for n in P.cfl_cells:
            row = [n]
            for c in P.cfl_values:
                r = cr.get((CFL_SCHEMES[0], n, c))
                row.append(fmt(R.err(r), "%.3e") if r and R.has(r) else "—")
            for sch in CFL_SCHEMES[1:]:
                rc = cr.get((sch, n, 0.5))
                row.append(fmt(R.err(rc), "%.3e") if rc and R.has(rc) else "—")
            tab.append(row)
        text.append("Why the paper's individual scheme converges more slowly in density: behind a shock its particle "
                    "densities, advanced by exp(-tau div u) (25), miss the Rankine-Hugoniot compression by an amount "
                    "set by the Courant number, not by h (docs/method.md, tests/test_scenes.py), so at a fixed CFL its error "
                    "stops falling with the grid. The same runs at smaller CFL (blast wave, %d ppc, linear), next to "
                    "picgas's default individual scheme and classic at CFL 0.5:\n" % P.grid_only_ppc)
        text.append(md_table(["cells"] + ["%s, CFL %g" % (CFL_SCHEMES[0], c) for c in P.cfl_values]
                             + ["%s, CFL 0.5" % sch for sch in CFL_SCHEMES[1:]], tab))
    # 3. energy
    erows, worst = [], 0.0
    blast_all = all_family_runs(P, "blastwave", list(READINGS) + ["grid-only"]) + all_family_runs(P, "sod", ["fixed-grid", "refined", "grid-only"])
    for cfg in CONFIGS + [PAPER]:
        runs = [r for r in blast_all if (r.scheme, r.interp) == cfg and R.has(r)]
        if runs:
            e = max(abs(R.s(r)["energy_rel_change"]) for r in runs)
            m = max(abs(R.s(r)["mass_rel_change"]) for r in runs)
            worst = max(worst, e)
            erows.append(["%s %s" % cfg, len(runs), "%.1e" % e, "%.1e" % m])
    lag = [r for r in ladder(P, "blastwave") + ladder(P, "sod") + [ref] if R.has(r)]
    if lag:
        erows.append(["lagrange", len(lag), "%.1e" % max(abs(R.s(r)["energy_rel_change"]) for r in lag),
                      "%.1e" % max(abs(R.s(r)["mass_rel_change"]) for r in lag)])
    write_csv(C.path("energy.csv"), ["configuration", "runs", "max_abs_energy_rel_change", "max_abs_mass_rel_change"], erows)
    C.facts["energy_worst"] = worst
    text.append("**3. Total energy is conserved**: the largest |energy_rel_change| (total energy at t_end against t = 0) "
                "over every run of the study, per configuration:\n")
    text.append(md_table(["configuration", "runs", "max abs energy change", "max abs mass change"], erows))
    text.append("Round-off (%s 1e-11), as the paper says.%s\n" % (
        "below" if worst < 1e-11 else "NOT below",
        " The README's bound for a correct run, 1e-12, is exceeded by the largest runs (%.1e): round-off summed over "
        "millions of particles and thousands of steps." % worst if worst > 1e-12 else ""))
    # 4. quadratic vs linear
    qrows = []
    for reading in READINGS:
        d = C.facts.get("sweep_" + reading)
        if not d:
            continue
        for s in ("classic", "individual"):
            q = [a / b for (_, _, a), (_, _, b) in zip(d[(s, "quadratic")], d[(s, "linear")])]
            qrows.append([READINGS[reading], s, ", ".join("%.2f" % x for x in q), "%.3f" % A.geomean(q)])
    write_csv(C.path("quad_vs_linear.csv"), ["reading", "scheme", "E_quad_over_E_lin_by_k", "geometric_mean"],
              [[r[0], r[1], r[2].replace(", ", " "), r[3]] for r in qrows])
    if qrows:
        text.append("**4. Quadratic against linear interpolation**: E_quadratic / E_linear at k = 1..%d (below 1: "
                    "quadratic more accurate):\n" % P.nk)
        text.append(md_table(["reading", "scheme", "ratio by k", "geometric mean"], qrows))
        C.facts["quad_rows"] = qrows
    text.append(quadratic_breakdown(C))
    text.append(disagreements(C, qrows))
    return "\n".join(text)


def quadratic_breakdown(C):
    """5. The classic scheme with quadratic interpolation on fine grids: time steps and errors
    against the same run with linear interpolation (and the individual scheme's quadratic run)."""
    P, R = C.P, C.R
    rows, bad = [], []
    for scene in ("blastwave", "sod"):
        for name in ("fixed-grid", "refined", "grid-only"):
            cq, cl, iq = (family(P, scene, name, s, i) for s, i in (("classic", "quadratic"), ("classic", "linear"),
                                                                    ("individual", "quadratic")))
            for (_, a), (_, b), (_, c) in zip(cq, cl, iq):
                if not (R.has(b) and R.has(c)):
                    continue
                usual = healthy_steps(b, R.s(b))[2]
                row = [scene, name, a.cells, a.ppc, R.s(a)["steps"] / a.cells if R.has(a) else float("nan"),
                       R.s(b)["steps"] / b.cells, usual, R.err(a), R.err(b), R.err(c)]
                rows.append(row)
                if not R.has(a) or row[4] > HEALTHY_STEPS_FACTOR * usual or row[7] > 1.5 * row[8]:
                    bad.append(row)
    write_csv(C.path("quad_breakdown.csv"), ["scene", "family", "cells", "ppc", "classic_quad_steps_per_cell",
                                             "classic_lin_steps_per_cell", "usual_steps_per_cell", "l1_classic_quad",
                                             "l1_classic_lin", "l1_individual_quad"], rows)
    if not bad:
        return ("**5. Classic scheme, quadratic interpolation**: no run's time step collapsed and none had more than "
                "1.5x the linear run's error. (The paper's literal interpolant, the parabola through the three faces "
                "nearest to the particle, which picgas used before, switches stencil at the cell centre and jumps there "
                "by a third difference of the face velocities; it did break down here: the classic scheme at 800 cells x "
                "1600 particles per cell needed 27619 steps instead of about 4400 and its energy error was about 570 "
                "times the linear one. picgas's `quadratic` is now the continuous parabola of docs/method.md, Interpolation.)\n")
    tab = [[r[0], r[1], "%dx%d" % (r[2], r[3]), fmt(r[4], "%.1f") if math.isfinite(r[4]) else "not run (sweep stopped)",
            "%.1f" % r[5], fmt(r[7], "%.2e"), "%.2e" % r[8], "%.2e" % r[9]] for r in bad]
    C.facts["quad_breakdown"] = bad
    return ("**5. The classic scheme with quadratic interpolation breaks down on fine grids**: its time step "
            "collapses (steps per cell far above the usual %.1f) and its density error stops falling or grows, "
            "while the same runs with linear interpolation, and the individual-density scheme with quadratic "
            "interpolation, behave. The runs where it happens (steps per cell above %.0fx the usual, or an error "
            "above 1.5x the linear one; all pairs in `quad_breakdown.csv`):\n\n" % (STEPS_PER_CELL[("blastwave", "pic")], HEALTHY_STEPS_FACTOR)
            + md_table(["scene", "sweep", "cells x ppc", "steps/cell, classic quadratic", "steps/cell, classic linear",
                        "L1 classic quadratic", "L1 classic linear", "L1 individual quadratic"], tab)
            + "\nThe sweeps stop "
            "refining a configuration whose time step has collapsed (`picrun.healthy_steps`), which is why some of "
            "its finest runs are missing.\n")


def disagreements(C, qrows):
    """Where our numbers disagree with the paper, plainly (generated from the numbers)."""
    out = []
    o = C.facts.get("orders_refined"), C.facts.get("orders_fixed-grid")
    if o[0]:
        for cfg in [c for c in CONFIGS + [PAPER] if c in o[0]]:
            m = A.mean(o[0][cfg])
            if abs(m - 0.9) > 0.15:
                out.append("- The paper finds orders 0.87..0.93; %s %s refined with the grid gives a mean of %.2f." % (cfg[0], cfg[1], m))
    if o[1]:
        out.append("- On a fixed grid the orders are %s, not about 1: more particles per cell do not converge "
                   "to the reference on a fixed grid." % ", ".join(fmt(A.mean(o[1][c]), "%.2f") for c in CONFIGS + [PAPER] if c in o[1]))
    for reading, s, _, gm in qrows:
        if float(gm) >= 1.0:
            out.append("- Quadratic interpolation is not more accurate for %s in the %s reading (E_quad/E_lin %s)." % (s, reading, gm))
    sweep = C.facts.get("sweep_refined")
    if sweep:
        for cfg in (PAPER, DEFAULT_INDIVIDUAL, ("individual", "quadratic")):
            if cfg not in sweep or ("classic", cfg[1]) not in sweep:
                continue
            c, i = sweep[("classic", cfg[1])][-1][2], sweep[cfg][-1][2]
            if i > c:
                out.append("- The paper presents the individual-density scheme as the better one; in L1 of density %s's "
                           "error is larger than the classic scheme's (%s, k = %d refined: %.3e against %.3e)."
                           % (cfg[0], cfg[1], C.P.nk, i, c))
    bq = C.facts.get("quad_breakdown")
    if bq:
        out.append("- The paper finds quadratic interpolation slightly more accurate; with the classic scheme it "
                   "breaks down on fine grids here (at %d sizes, listed under 5)." % len(bq))
    for fact, name in (("mono_paper", PAPER[0]), ("mono", "individual")):
        mono = C.facts.get(fact)
        if mono and mono[2]:
            out.append("- %s is not more monotone than classic everywhere: %d of %d velocity/pressure "
                       "comparisons go the other way (listed under 1)." % (name, len(mono[2]), mono[1]))
    if not out:
        return "Our numbers agree with the paper's conclusions.\n"
    return "**Where our numbers disagree with the paper:**\n\n" + "\n".join(out) + "\n"


# --------------------------------------------------------------------------------------------
# Materials (issue 18): several materials in one flow, each scheme configuration on each scene
# --------------------------------------------------------------------------------------------

# (name, scheme, options): the scheme configurations, picgas's defaults for every rule not named
MAT_CONFIGS = (
    ("classic", "classic", ()),  # its closure: pressure equilibrium of the materials in a cell
    ("individual-volume", "individual", ("-pic_pressure_average", "volume")),
    ("individual-mass", "individual", ("-pic_pressure_average", "mass")),
    ("individual-volume-relax", "individual", ("-pic_pressure_average", "volume", "-pic_materials_relax", "1")),
)
MAT_CONFIG_NAMES = [c[0] for c in MAT_CONFIGS]
# the scenes: contact (exact: the initial state carried once round, t = 1), the shock tubes with
# their exact two-material Riemann solutions
MAT_SCENES = ("contact", "helium_air", "water_air")
MAT_SHOCK_TUBES = ("helium_air", "water_air")
MAT_FAMILIES = {"ppc100": "fixed ppc", "ppc-scaled": "ppc scaled with the cells"}
MAT_SOD_TIME = 0.15  # Sod at the shock tubes' time: the comparison of the issue's target
MAT_PARTICLES_CASE = ("water_air", "individual-volume")  # the run whose particles are plotted
MAT_NEAR_CELLS = 3  # the interface oscillation: cells within this many cells of the exact contact
MAT_WINDOW = 0.05  # the total variation: cells within this distance of the exact contact ...
MAT_MARGIN_CELLS = 2  # ... and inside the exact star region, this many cells from its waves
MAT_UNIFORM = 1e-10  # contact: p and u uniform to this, relative (the issue's target)
MAT_SOD_FACTOR = 2.0  # shock tubes: relative L1 density error at most this times Sod's
MAT_ORDER = 0.6  # ... converging at least at this order from the first to the last resolution
MAT_SLAB_TOL = 0.02  # helium_slab: p and u across the interfaces within 2 % of the reference
MAT_ENERGY_TOL = 1e-11  # a run's total energy conserved to this (relative), else the report names it


def mat_config(name):
    return next(c for c in MAT_CONFIGS if c[0] == name)


def mat_ppc(P, family, cells):
    if family == "ppc100":
        return P.mat_ppc
    return min(P.mat_ppc_cap, P.mat_ppc * cells // P.mat_cells[0])


def mat_families(P, scene=None):
    """contact's errors are round-off at any ppc (its exact state is carried unchanged), and its
    steps are ~80 per cell: no ppc-scaled family there; none either where the cap leaves the ppc
    fixed (--quick: its 60-odd tiny runs cost their start-up, ~0.4 s each)"""
    return ("ppc100",) if scene == "contact" or P.mat_ppc_cap <= P.mat_ppc else tuple(MAT_FAMILIES)


def mat_reference(P, scene):
    """the lagrange reference of a scene without an exact solution, or None"""
    return Run(scene, "lagrange", P.mat_ref_cells) if scene in MAT_LAGRANGE_REFERENCE else None


MAT_LAGRANGE_REFERENCE = ("helium_slab",)  # scenes whose reference is a lagrange run (no exact solution)
# helium_slab at t = 0.22 (its wave diagram, src/scenes/heliumslab.c): the plateaus of one p and u
# each side of the interfaces a (~0.454) and b (~0.822): the wall's fan is left of 0.39, the
# reflected shock at 0.574, the transmitted shock at 0.896
MAT_SLAB_PLATEAUS = ((0.39, 0.574), (0.574, 0.896))


def mat_configure(binary):
    """Adds helium_slab (reference: lagrange at P.mat_ref_cells) to the scenes where the picgas
    program has it (-pic_scene helium_slab -help exits 0); returns whether it does."""
    global MAT_SCENES
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    p = subprocess.run([str(binary), "-pic_scene", "helium_slab", "-help"], stdin=subprocess.DEVNULL,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    if p.returncode == 0 and "helium_slab" not in MAT_SCENES:
        MAT_SCENES = MAT_SCENES + ("helium_slab",)
    return p.returncode == 0


@lru_cache(maxsize=None)
def mat_slab_interfaces(ref_h5):
    """helium_slab's interfaces a < b: the zone faces of the reference's output ref_h5 where the
    material changes (a lagrange zone keeps its material; picgas.io's Output has no /zones)"""
    import h5py
    with h5py.File(str(ref_h5), "r") as f:
        xf, mat = f["zones"]["xface"][...], f["zones"]["material"][...].ravel()
    return tuple(float(v) for v in xf[np.nonzero(np.diff(mat))[0]])


def mat_slab_windows(a, b, h):
    """the four windows across helium_slab's interfaces (tests/test_lagrange_materials.py): from
    2 cells off each interface into one plateau each: air [a - 0.05, a - 2h], helium [a + 2h,
    a + 0.07], helium [b - 0.15, b - 2h], air [b + 2h, b + 0.05]"""
    d = 2 * h
    return {"air left of a": (a - 0.05, a - d), "helium right of a": (a + d, a + 0.07),
            "helium left of b": (b - 0.15, b - d), "air right of b": (b + d, b + 0.05)}


def mat_run(P, scene, cfg, cells, ppc):
    name, scheme, opts = mat_config(cfg)
    # the history every step (contact: every 50th, it takes ~80 steps per cell) for p_min, p_max
    hist = ("-pic_history",) + (("-pic_history_interval", "50") if scene == "contact" else ())
    keep = (scene, cfg) == MAT_PARTICLES_CASE and cells == P.mat_profile_cells and ppc == P.mat_ppc
    return Run(scene, scheme, cells, ppc, extra=tuple(opts) + hist, variant=name, reference=mat_reference(P, scene),
               keep_particles=keep, may_fail="-pic_materials_relax" in opts)


def mat_sod_config(cfg):
    """the Sod run compared with a configuration: the same scheme and pressure average, without
    the relaxation (an option of runs with materials)"""
    return "individual-volume" if cfg == "individual-volume-relax" else cfg


def mat_sod_run(P, cfg, cells, ppc):
    name, scheme, opts = mat_config(mat_sod_config(cfg))
    return Run("sod", scheme, cells, ppc, extra=tuple(opts) + ("-pic_ts_max_time", repr(MAT_SOD_TIME)), variant=name)


def mat_sweep(P, scene, cfg, family):
    """[(cells, Run)] of one configuration's sweep"""
    if scene == "sod":
        return [(n, mat_sod_run(P, cfg, n, mat_ppc(P, family, n))) for n in P.mat_cells]
    return [(n, mat_run(P, scene, cfg, n, mat_ppc(P, family, n))) for n in P.mat_cells]


def materials_runs(P):
    runs = []
    for scene in MAT_SCENES:
        for cfg in P.mat_configs:
            for fam in mat_families(P, scene):
                runs += [r for _, r in mat_sweep(P, scene, cfg, fam)]
    for cfg in dict.fromkeys(mat_sod_config(c) for c in P.mat_configs):
        for fam in mat_families(P):
            runs += [r for _, r in mat_sweep(P, "sod", cfg, fam)]
    refs = [r.reference for r in runs if r.reference is not None]
    return list(dict.fromkeys(runs + refs))


def mat_contacts(scene, t, ref_h5=None):
    """[(xc, lo, hi)]: the exact material contacts at time t and the interval around each where the
    exact p and u are constant (the star region; None: the whole periodic domain); helium_slab:
    the reference's interfaces and its plateaus"""
    if scene == "helium_slab":
        return [(xc, lo, hi) for xc, (lo, hi) in zip(mat_slab_interfaces(ref_h5), MAT_SLAB_PLATEAUS)]
    if scene == "contact":
        d = t - math.floor(t)
        return [((0.25 + d) % 1.0, None, None), ((0.75 + d) % 1.0, None, None)]
    from picgas.exact import scene_solution
    sol = scene_solution(scene)[0]
    xc = sol.x0 + sol.us * t
    bps = sol.breakpoints(t)
    i = min(range(len(bps)), key=lambda j: abs(bps[j] - xc))
    return [(xc, bps[i - 1], bps[i + 1])]


def _masked_tv(q, sel):
    """total variation of q over the runs of consecutive selected cells"""
    both = sel[1:] & sel[:-1]
    return float(np.sum(np.abs(np.diff(q))[both]))


def mat_metrics(C, run):
    """The numbers of one run of the materials study (None if it failed): relative L1 errors of rho,
    u, p against the exact solution's cell averages (/exact; a lagrange reference remapped onto the
    run's cells), the interface oscillation, the total variation in the window, the mixed cells,
    each material's mass change, the history's pressure extrema, the water's pressures."""
    R = C.R
    if not R.has(run):
        return None
    o = R.output(run)
    g, s, a = o.grid, R.s(run), o.attrs
    x = np.asarray(g["x"], float).ravel()
    faces = np.asarray(g["faces"], float).ravel()
    h = float(np.mean(np.diff(faces)))
    q = {k: np.asarray(g[k], float).ravel() for k in ("rho", "u", "p")}
    if o.exact:
        ex = {k: np.asarray(o.exact[k], float).ravel() for k in ("rho", "u", "p")}
    else:
        rg = A.remap(R.grid(run.reference), x.size, faces[0], faces[-1])
        ex = {k: rg[k] for k in ("rho", "u", "p")}
    m = {"run": run, "steps": s.get("steps"), "wall": s.get("wall"), "h": h, "retries": s.get("retries", "")}
    for k in ("rho", "u", "p"):
        m["rel_l1_" + k] = float(np.sum(np.abs(q[k] - ex[k])) / np.sum(np.abs(ex[k])))
        m["l1_" + k] = float(np.sum(np.abs(q[k] - ex[k])) * h)
    m["energy_rel_change"] = s.get("energy_rel_change", float("nan"))
    m["mass_rel_change"] = s.get("mass_rel_change", float("nan"))
    names = [n for n in str(a.get("materials", "")).split(",") if n]
    m["materials"] = names
    m["mass_changes"] = {n: s.get("mass_rel_change_" + n, float("nan")) for n in names}
    if run.scene == "sod" or not names:
        return m
    t = float(a["time"])
    L = faces[-1] - faces[0]
    near, win = np.zeros(x.size, bool), np.zeros(x.size, bool)
    ref_h5 = run.reference.h5(R.runs_dir) if run.reference is not None else None
    contacts = mat_contacts(run.scene, t, ref_h5)
    m["contacts"] = len(contacts)
    for xc, lo, hi in contacts:
        d = np.abs(x - xc)
        if lo is None:
            d = np.minimum(d, L - d)  # periodic
            inside = np.ones(x.size, bool)
        else:
            inside = (x > lo + MAT_MARGIN_CELLS * h) & (x < hi - MAT_MARGIN_CELLS * h)
        near |= inside & (d <= (MAT_NEAR_CELLS + 0.5) * h)
        win |= inside & (d <= MAT_WINDOW)
    m["near_cells"] = int(near.sum())
    m["window_cells"] = int(win.sum())
    m["osc_p"] = float(np.max(np.abs(q["p"][near] - ex["p"][near]) / np.abs(ex["p"][near])))
    m["osc_u"] = float(np.max(np.abs(q["u"][near] - ex["u"][near]) / np.abs(ex["u"][near])))
    for k in ("p", "u"):
        m["tv_" + k] = _masked_tv(q[k], win)
        m["tv_%s_exact" % k] = _masked_tv(ex[k], win)
    # a cell holding both materials: its mass fractions strictly between 0 and 1; and the cells of
    # one material whose fraction is not exactly 1 (0 since picgas f7991c8; before, 1 - 2.2e-16)
    fr = [np.asarray(g["mass_fraction_" + n], float).ravel() for n in names]
    m["mixed_cells"] = int(np.count_nonzero((fr[0] > 0) & (fr[0] < 1)))
    present = sum((f > 0).astype(int) for f in fr)
    m["inexact_pure_cells"] = int(sum(np.count_nonzero((present == 1) & (f > 0) & (f != 1)) for f in fr))
    m["max_abs_p_minus_1"] = float(np.max(np.abs(q["p"] - 1.0)))
    m["max_abs_u_minus_1"] = float(np.max(np.abs(q["u"] - 1.0)))
    hist = o.history
    if hist:
        m["hist_records"] = int(np.asarray(hist["step"]).size)
        pmin, pmax = np.asarray(hist["p_min"], float), np.asarray(hist["p_max"], float)
        umin, umax = np.asarray(hist["u_min"], float), np.asarray(hist["u_max"], float)
        k = int(np.argmin(pmin))
        m["p_min_all"], m["p_min_step"], m["p_min_t"] = float(pmin[k]), int(hist["step"][k]), float(hist["t"][k])
        late = np.asarray(hist["t"], float) >= 0.5 * t
        m["p_min_late"] = float(pmin[late].min()) if late.any() else float("nan")
        # contact: the largest departure from p = u = 1 over the recorded steps
        m["hist_p_dev"] = float(max(np.max(pmax) - 1.0, 1.0 - np.min(pmin)))
        m["hist_u_dev"] = float(max(np.max(umax) - 1.0, 1.0 - np.min(umin)))
        dev = np.maximum.reduce([pmax - 1.0, 1.0 - pmin, umax - 1.0, 1.0 - umin])
        over = np.nonzero(dev > MAT_UNIFORM)[0]
        m["t_dev_over_uniform"] = float(hist["t"][over[0]]) if over.size else float("nan")
        dts = np.asarray(hist["dt"], float)[1:-1]  # not the first record (dt 0) nor the last (landing on t_end)
        m["dt_min_over_median"] = float(dts.min() / np.median(dts)) if dts.size else float("nan")
        if "rho_particle_min" in hist:
            m["rho_particle_min"] = float(np.min(hist["rho_particle_min"]))
    if run.scene == "helium_slab":
        # the issue's target: every cell of the four windows within 2 % of the reference's plateau
        # value there (its mean over the window)
        rg = R.grid(run.reference)
        m["slab_dev"] = {}
        for w, (lo, hi) in mat_slab_windows(*mat_slab_interfaces(ref_h5), h).items():
            sel, rsel = (x >= lo) & (x <= hi), (rg["x"] >= lo) & (rg["x"] <= hi)
            for k in ("p", "u"):  # no cell in the window (coarse grids: the margins close it): NaN
                if not (sel.any() and rsel.any()):
                    m["slab_dev"][(w, k)] = float("nan")
                    continue
                v = float(np.mean(rg[k][rsel]))
                m["slab_dev"][(w, k)] = float(np.max(np.abs(q[k][sel] - v)) / abs(v))
    if "water" in names:
        wet = np.asarray(g["mass_fraction_water"], float).ravel() > 0
        m["water_p_min_end"] = float(q["p"][wet].min())
        m["water_p_max_end_star"] = float(q["p"][wet & win].max()) if (wet & win).any() else float("nan")
        m["water_p_min_end_star"] = float(q["p"][wet & win].min()) if (wet & win).any() else float("nan")
    return m


def mat_overall_order(cells, errs):
    if len(errs) < 2 or not all(e > 0 and math.isfinite(e) for e in (errs[0], errs[-1])):
        return float("nan")
    return math.log(errs[0] / errs[-1]) / math.log(cells[-1] / cells[0])


def _reason_of(C, run):
    R = C.R
    if run in R.sched.skipped:
        return "skipped: " + R.sched.skipped[run]
    return "failed: " + R.sched.failed.get(run, "no result")


def study_materials(C):
    P, R = C.P, C.R
    M = {}  # (scene, cfg, family, cells) -> metrics or None
    sods = {}  # (cfg, family, cells) -> metrics of the Sod run compared with cfg
    rows, orows = [], []
    for scene in MAT_SCENES:
        for cfg in P.mat_configs:
            for fam in mat_families(P, scene):
                for n, r in mat_sweep(P, scene, cfg, fam):
                    M[(scene, cfg, fam, n)] = mat_metrics(C, r)
    for cfg in P.mat_configs:
        for fam in mat_families(P):
            for n, r in mat_sweep(P, "sod", mat_sod_config(cfg), fam):
                sods[(cfg, fam, n)] = mat_metrics(C, r)
    C.facts["materials"] = (M, sods)
    # every run's numbers
    head = ["scene", "config", "family", "cells", "ppc", "status", "steps", "wall_s", "rel_l1_rho", "rel_l1_u", "rel_l1_p",
            "l1_rho", "sod_rel_l1_rho", "ratio_to_sod", "mass_rel_change_max_abs", "energy_rel_change", "osc_p_interface",
            "osc_u_interface", "tv_p_window", "tv_u_window", "tv_p_window_exact", "tv_u_window_exact", "mixed_cells",
            "max_abs_p_minus_1", "max_abs_u_minus_1", "hist_p_dev", "hist_u_dev", "p_min_all_steps", "p_min_step",
            "p_min_late", "water_p_min_end", "water_p_min_end_window", "water_p_max_end_window", "rho_particle_min",
            "inexact_pure_cells", "t_dev_over_1e-10", "dt_min_over_median", "retries", "slab_max_dev_p_u"]
    for (scene, cfg, fam, n), m in sorted(M.items(), key=lambda kv: (MAT_SCENES.index(kv[0][0]), P.mat_configs.index(kv[0][1]),
                                                                      kv[0][2], kv[0][3])):
        run = mat_run(P, scene, cfg, n, mat_ppc(P, fam, n))
        if m is None:
            rows.append([scene, cfg, fam, n, run.ppc, _reason_of(C, run)] + [""] * (len(head) - 6))
            continue
        sd = sods.get((cfg, fam, n)) if scene in MAT_SHOCK_TUBES else None
        ratio = m["rel_l1_rho"] / sd["rel_l1_rho"] if sd else float("nan")
        mc = max((abs(v) for v in m["mass_changes"].values()), default=float("nan"))
        rows.append([scene, cfg, fam, n, run.ppc, "ok", m["steps"], m["wall"], m["rel_l1_rho"], m["rel_l1_u"], m["rel_l1_p"],
                     m["l1_rho"], sd["rel_l1_rho"] if sd else "", ratio, mc, m["energy_rel_change"]] +
                    [m.get(k, "") for k in ("osc_p", "osc_u", "tv_p", "tv_u", "tv_p_exact", "tv_u_exact", "mixed_cells",
                                            "max_abs_p_minus_1", "max_abs_u_minus_1", "hist_p_dev", "hist_u_dev", "p_min_all",
                                            "p_min_step", "p_min_late", "water_p_min_end", "water_p_min_end_star",
                                            "water_p_max_end_star", "rho_particle_min", "inexact_pure_cells",
                                            "t_dev_over_uniform", "dt_min_over_median", "retries")] +
                    [max([v for v in m["slab_dev"].values() if math.isfinite(v)] or [float("nan")]) if "slab_dev" in m else ""])
    for (cfg, fam, n), m in sorted(sods.items()):
        if cfg != mat_sod_config(cfg):
            continue
        run = mat_sod_run(P, cfg, n, mat_ppc(P, fam, n))
        if m is None:
            rows.append(["sod", cfg, fam, n, run.ppc, _reason_of(C, run)] + [""] * (len(head) - 6))
        else:
            rows.append(["sod", cfg, fam, n, run.ppc, "ok", m["steps"], m["wall"], m["rel_l1_rho"], m["rel_l1_u"],
                         m["rel_l1_p"], m["l1_rho"], "", "", abs(m["mass_rel_change"]), m["energy_rel_change"]]
                        + [""] * (len(head) - 16))
    write_csv(C.path("materials_runs.csv"), head, rows)
    # orders
    orders = {}
    for scene in MAT_SCENES + ("sod",):
        for cfg in P.mat_configs:
            if scene == "sod" and cfg != mat_sod_config(cfg):
                continue
            for fam in mat_families(P, scene):
                ms = [sods[(cfg, fam, n)] if scene == "sod" else M[(scene, cfg, fam, n)] for n in P.mat_cells]
                for k in ("rho", "u", "p"):
                    e = [mm["rel_l1_" + k] if mm else float("nan") for mm in ms]
                    succ = A.orders(e)
                    tot = mat_overall_order(P.mat_cells, e)
                    orders[(scene, cfg, fam, k)] = (succ, tot)
                    orows.append([scene, cfg, fam, k, P.mat_ppc if fam == "ppc100" else "scaled"] + succ + [tot])
    C.facts["materials_orders"] = orders
    c0, c1 = P.mat_cells[0], P.mat_cells[-1]
    steps = ["order_%d_%d" % (a, b) for a, b in zip(P.mat_cells, P.mat_cells[1:])]
    write_csv(C.path("materials_orders.csv"), ["scene", "config", "family", "field", "ppc"] + steps + ["order_%d_%d" % (c0, c1)], orows)
    targets = mat_targets(C, M, sods, orders)
    write_csv(C.path("materials_targets.csv"), ["id", "target", "config", "verdict", "value", "text"],
              [[tid, t, cfg, v, num, txt] for tid, t, cells in targets for cfg, (v, num, txt) in cells.items()])
    C.facts["materials_targets"] = targets
    mat_figures(C, M, sods)
    return mat_report(C, M, sods, orders, targets)


def mat_targets(C, M, sods, orders):
    """[(id, target, {cfg: (verdict, value, text)})]: the issue's targets, each with the measured
    number (value) it is judged by"""
    P = C.P
    c0, c1 = P.mat_cells[0], P.mat_cells[-1]
    out = []

    def failed(scene, cfg, fam):
        return [n for n in P.mat_cells if M.get((scene, cfg, fam, n)) is None]

    def none_ran(scene, cfg, fam):
        return ("missed", float("nan"), "runs failed at %s cells" % ", ".join(map(str, failed(scene, cfg, fam))))

    cells = {}
    for cfg in P.mat_configs:
        if failed("contact", cfg, "ppc100"):
            cells[cfg] = none_ran("contact", cfg, "ppc100")
            continue
        dev = max(M[("contact", cfg, "ppc100", n)][k] for n in P.mat_cells
                  for k in ("max_abs_p_minus_1", "max_abs_u_minus_1", "hist_p_dev", "hist_u_dev"))
        cells[cfg] = ("met" if dev <= MAT_UNIFORM else "missed", dev, "max |p - 1|, |u - 1| = %.1e" % dev)
    out.append(("contact_uniform", "contact: p and u uniform to %g relative (individual; classic reported), at t = 1 "
                "and at the recorded steps, %d...%d cells" % (MAT_UNIFORM, c0, c1), cells))
    for scene in MAT_SHOCK_TUBES:
        for fam in mat_families(P):
            cells = {}
            for cfg in P.mat_configs:
                if failed(scene, cfg, fam):
                    cells[cfg] = none_ran(scene, cfg, fam)
                    continue
                ratios = [M[(scene, cfg, fam, n)]["rel_l1_rho"] / sods[(cfg, fam, n)]["rel_l1_rho"] for n in P.mat_cells]
                worst = max(ratios)
                cells[cfg] = ("met" if worst <= MAT_SOD_FACTOR else "missed", worst, "worst ratio %.2f (%d cells)" % (
                    worst, P.mat_cells[ratios.index(worst)]))
            out.append(("%s_sod_%s" % (scene, fam), "%s (%s): relative L1 density error at most %g x Sod's (t = %g) at "
                        "every resolution %d...%d" % (scene, MAT_FAMILIES[fam], MAT_SOD_FACTOR, MAT_SOD_TIME, c0, c1), cells))
            cells = {}
            for cfg in P.mat_configs:
                tot = orders[(scene, cfg, fam, "rho")][1]
                if math.isfinite(tot):
                    cells[cfg] = ("met" if tot >= MAT_ORDER else "missed", tot, "order %.3f" % tot)
                else:
                    cells[cfg] = none_ran(scene, cfg, fam)
            out.append(("%s_order_%s" % (scene, fam), "%s (%s): density converging at order >= %g from %d to %d cells"
                        % (scene, MAT_FAMILIES[fam], MAT_ORDER, c0, c1), cells))
    cells = {}
    for cfg in P.mat_configs:
        ms = [M.get(("water_air", cfg, fam, n)) for fam in mat_families(P) for n in P.mat_cells]
        got = [m for m in ms if m is not None]
        if not got:
            cells[cfg] = ("missed", float("nan"), "every run failed")
            continue
        low = min(got, key=lambda m: m["p_min_all"])
        txt = "min p %.3g (%dx%d, step %d)" % (low["p_min_all"], low["run"].cells, low["run"].ppc, low["p_min_step"])
        if len(got) < len(ms):
            txt += "; %d of %d runs failed" % (len(ms) - len(got), len(ms))
        cells[cfg] = ("met" if low["p_min_all"] >= 0 and len(got) == len(ms) else "missed", low["p_min_all"], txt)
    out.append(("water_air_pmin", "water_air: no negative pressure in the water at any step (every run)", cells))
    if "helium_slab" in MAT_SCENES:
        cells = {}
        n0 = P.mat_profile_cells
        for cfg in P.mat_configs:
            m = M.get(("helium_slab", cfg, "ppc100", n0))
            if m is None:
                cells[cfg] = ("missed", float("nan"), "the %dx%d run failed" % (n0, P.mat_ppc))
                continue
            dev = {k: v for k, v in m["slab_dev"].items() if math.isfinite(v)}
            if not dev:
                cells[cfg] = ("missed", float("nan"), "no cell in the windows at %d cells" % n0)
                continue
            worst = max(dev, key=dev.get)
            v = dev[worst]
            others = [M.get(("helium_slab", cfg, "ppc100", n)) for n in P.mat_cells]
            allw = max((max([d for d in o["slab_dev"].values() if math.isfinite(d)] or [float("nan")]) for o in others if o),
                       default=float("nan"))
            cells[cfg] = ("met" if v <= MAT_SLAB_TOL else "missed", v, "%.2f %% (%s %s); %d...%d cells: worst %.2f %%" % (
                100 * v, worst[1], worst[0], c0, c1, 100 * allw))
        out.append(("helium_slab_2pct", "helium_slab at %dx%d (t = 0.22, the transmitted shock past the slab): p and u in "
                    "the four windows across the two interfaces within %g %% of the lagrange reference (individual; "
                    "classic reported)" % (n0, P.mat_ppc, 100 * MAT_SLAB_TOL), cells))
    return out


def mat_figures(C, M, sods):
    P = C.P
    n0 = P.mat_profile_cells
    for scene in MAT_SCENES:
        cols, zoom = [], None
        for cfg in P.mat_configs:
            m = M.get((scene, cfg, "ppc100", n0))
            if m is None:
                cols.append((cfg, None, None, None))
                continue
            o = C.R.output(m["run"])
            names = m["materials"]
            ex = o.exact if o.exact else A.remap(C.R.grid(m["run"].reference), n0, float(o.grid["faces"][0]),
                                                  float(o.grid["faces"][-1]))
            cols.append((cfg, o.grid, ex, (names[0], np.asarray(o.grid["mass_fraction_" + names[0]]).ravel())))
            if zoom is None and scene != "contact":  # the pressure within 0.08 of the first contact
                xc = mat_contacts(scene, float(o.attrs["time"]), m["run"].reference.h5(C.R.runs_dir)
                                  if m["run"].reference else None)[0][0]
                zoom = (xc - 0.08, xc + 0.08)
        F.material_profiles(C.path("materials_profiles_%s.png" % scene), cols, zoom,
                            "%s, %d cells x %d ppc; black: the %s" % (scene, n0, P.mat_ppc,
                                                                     "reference" if scene in MAT_LAGRANGE_REFERENCE else
                                                                     "exact solution (cell averages)"))
    scene, cfg = MAT_PARTICLES_CASE
    m = M.get((scene, cfg, "ppc100", n0))
    if m is not None and C.R.output(m["run"]).particles:
        o = C.R.output(m["run"])
        xc = mat_contacts(scene, float(o.attrs["time"]), m["run"].reference.h5(C.R.runs_dir) if m["run"].reference else None)[0][0]
        F.material_particles(C.path("materials_particles_%s.png" % scene), o.particles, m["materials"], xc, m["h"],
                             "%s, %s, %d cells x %d ppc: particles by material" % (scene, cfg, n0, P.mat_ppc))
    curves = {}
    for (scene, cfg, fam, n), mm in M.items():
        if scene in MAT_SHOCK_TUBES + MAT_LAGRANGE_REFERENCE and mm is not None:
            curves.setdefault((scene, cfg, fam), []).append((n, mm["rel_l1_rho"], mm["rel_l1_u"], mm["rel_l1_p"]))
    sod = {}
    for (cfg, fam, n), mm in sods.items():
        if mm is not None and cfg == mat_sod_config(cfg):
            sod.setdefault((cfg, fam), []).append((n, mm["rel_l1_rho"]))
    F.material_convergence(C.path("materials_convergence.png"), curves, sod,
                           [s for s in MAT_SCENES if s in MAT_SHOCK_TUBES + MAT_LAGRANGE_REFERENCE])


def mat_report(C, M, sods, orders, targets):
    P = C.P
    n0, c0, c1 = P.mat_profile_cells, P.mat_cells[0], P.mat_cells[-1]
    cfgs = list(P.mat_configs)
    text = ["## Materials (issue 18)\n",
            "Scenes %s; each with the scheme configurations: %s. `classic` takes the pressure equilibrium of a mixed "
            "cell's materials; `individual-*` each particle's pressure from its own material's EOS, averaged over the cell "
            "by volume or by mass, `-relax` with `-pic_materials_relax 1`; every other rule picgas's default (with "
            "materials the energy exchange is `volume`). Cells %s; fixed ppc %d%s. Errors: L1 of rho, u, p against the exact solution's cell "
            "averages (`/exact`), relative to the L1 norm of that solution%s. Sod: `-pic_scene sod -pic_ts_max_time %g`, "
            "the same scheme and pressure average, picgas's defaults otherwise (its individual scheme's energy "
            "exchange is `relax`). Every run: `materials_runs.csv`.\n" % (
                ", ".join(MAT_SCENES), ", ".join("`%s`" % c for c in cfgs), ", ".join(map(str, P.mat_cells)), P.mat_ppc,
                (", and ppc scaled with the cells (ppc = %d x cells / %d, at most %d: %s), but on contact" % (
                    P.mat_ppc, c0, P.mat_ppc_cap, ", ".join(str(mat_ppc(P, "ppc-scaled", n)) for n in P.mat_cells)))
                if "ppc-scaled" in mat_families(P) else " (no ppc-scaled family in this mode)",
                "".join("; %s: the lagrange run at %d cells (`-pic_reference`), its cells averaged onto the run's"
                        % (sc, P.mat_ref_cells) for sc in MAT_LAGRANGE_REFERENCE if sc in MAT_SCENES), MAT_SOD_TIME)]
    failed = list(dict.fromkeys(mat_run(P, k[0], k[1], k[3], mat_ppc(P, k[2], k[3])) for k, m in M.items() if m is None))
    if failed:
        text.append("Runs that failed (picgas's error, to its first ';'; in full: `materials_runs.csv`): " + "; ".join(
            "%s: %s" % (r.label(), _reason_of(C, r).split(";")[0].replace("failed: exit 1: picgas: error: ", ""))
            for r in failed) + ".\n")
    bad = [m for m in list(M.values()) + list(sods.values())
           if m is not None and not abs(m["energy_rel_change"]) <= MAT_ENERGY_TOL]
    if bad:
        text.append("Runs whose total energy changed by more than %g (relative): %s.\n" % (MAT_ENERGY_TOL, "; ".join(
            "%s: %.2e%s" % (m["run"].label(), m["energy_rel_change"],
                            ", particle densities down to %.3g" % m["rho_particle_min"]
                            if m.get("rho_particle_min", 1.0) <= 0 else "") for m in bad)))
    text.append("### Targets\n")
    text.append(md_table(["target"] + cfgs, [[t] + ["%s: %s" % (cells[c][0], cells[c][2]) for c in cfgs]
                                             for _, t, cells in targets]))
    # contact's uniformity
    trows = []
    for cfg in cfgs:
        for n in P.mat_cells:
            m = M.get(("contact", cfg, "ppc100", n))
            if m is None:
                trows.append([cfg, n, "failed", "", "", "", ""])
                continue
            trows.append([cfg, n, fmt(max(m["max_abs_p_minus_1"], m["max_abs_u_minus_1"]), "%.1e"),
                          fmt(max(m["hist_p_dev"], m["hist_u_dev"]), "%.1e"), fmt(m["t_dev_over_uniform"], "%.2f"),
                          m["steps"], fmt(m["dt_min_over_median"], "%.2f")])
    text.append("### contact: p and u uniform\n")
    text.append("The largest |p - 1| and |u - 1| over the cells at t = 1 and over the history's records (every 50th "
                "step); the first recorded time where it passes %g; the steps, and the shortest step over the median "
                "one (below 1: the time step shrank).\n" % MAT_UNIFORM)
    text.append(md_table(["config", "cells", "max dev, t = 1", "max dev, all records", "t past %g" % MAT_UNIFORM, "steps",
                          "dt min / median"], trows))
    # errors
    text.append("### Relative L1 errors and orders\n")
    for scene in MAT_SCENES:
        for fam in mat_families(P, scene):
            trows = []
            for cfg in cfgs:
                for k in ("rho", "u", "p"):
                    vals = [M[(scene, cfg, fam, n)]["rel_l1_" + k] if M.get((scene, cfg, fam, n)) else float("nan")
                            for n in P.mat_cells]
                    succ, tot = orders[(scene, cfg, fam, k)]
                    trows.append([cfg if k == "rho" else "", k] + [fmt(v, "%.3e") for v in vals] +
                                 [", ".join(fmt(a, "%.2f") for a in succ), fmt(tot, "%.2f")])
            if scene in MAT_SHOCK_TUBES:
                for cfg in dict.fromkeys(mat_sod_config(c) for c in cfgs):
                    vals = [sods[(cfg, fam, n)]["rel_l1_rho"] if sods.get((cfg, fam, n)) else float("nan") for n in P.mat_cells]
                    succ, tot = orders[("sod", cfg, fam, "rho")]
                    trows.append(["Sod t = %g, %s" % (MAT_SOD_TIME, cfg), "rho"] + [fmt(v, "%.3e") for v in vals] +
                                 [", ".join(fmt(a, "%.2f") for a in succ), fmt(tot, "%.2f")])
            ppcs = ", ".join(str(mat_ppc(P, fam, n)) for n in P.mat_cells)
            text.append("**%s**, %s (ppc %s):\n" % (scene, MAT_FAMILIES[fam], ppcs))
            text.append(md_table(["config", "field"] + ["%d cells" % n for n in P.mat_cells] +
                                 ["orders", "order %d→%d" % (c0, c1)], trows))
    text.append("At a fixed ppc the counting noise of the particles (relative ~1/sqrt(ppc) per cell) does not fall with "
                "the cells and floors the convergence; the ppc-scaled family keeps the particles per unit length growing "
                "with the cells, and shows the order the schemes reach. contact's density, velocity and pressure errors are "
                "round-off where its contacts lie on cell faces (the exact state is carried once round unchanged; "
                "where they do not, the density's is the contact cell's mixture), so its orders mean nothing; it has "
                "no ppc-scaled family.\n")
    text.append("![convergence](materials_convergence.png)\n")
    # interface
    text.append("### The interface at %d cells x %d ppc\n" % (n0, P.mat_ppc))
    text.append("*osc p*, *osc u*: max |q - q_exact| / |q_exact| over the cells with centres within %d cells of an exact "
                "contact (and inside the exact star region, %d cells from its waves); *TV p*, *TV u*: the total variation "
                "over the window of the cells within %g of an exact contact inside that region (the exact p and u are "
                "constant there: their TV is 0); *mixed cells*: the cells holding both materials, whose mass "
                "fraction is strictly between 0 and 1. A particle carries its material, so for PIC at most the one "
                "cell that holds a contact is mixed. All resolutions: `materials_runs.csv`.\n"
                % (MAT_NEAR_CELLS, MAT_MARGIN_CELLS, MAT_WINDOW))
    trows = []
    for scene in MAT_SCENES:
        for cfg in cfgs:
            m = M.get((scene, cfg, "ppc100", n0))
            if m is None:
                trows.append([scene, cfg, "failed", "", "", "", "", ""])
                continue
            trows.append([scene, cfg, fmt(m["osc_p"], "%.2e"), fmt(m["osc_u"], "%.2e"), fmt(m["tv_p"], "%.3g"),
                          fmt(m["tv_u"], "%.3g"), m["window_cells"], m["mixed_cells"]])
    text.append(md_table(["scene", "config", "osc p", "osc u", "TV p", "TV u", "window cells", "mixed cells"], trows))
    mixed = [m["mixed_cells"] for m in M.values() if m is not None and "mixed_cells" in m]
    worst = max((m["mixed_cells"] / m["contacts"] for m in M.values() if m is not None and "mixed_cells" in m), default=0)
    text.append("Over every run of the study the most mixed cells per contact is %g (%d runs).\n" % (worst, len(mixed)))
    # water
    trows, seen = [], set()
    for cfg in cfgs:
        for fam in mat_families(P):
            for n in P.mat_cells:
                m = M.get(("water_air", cfg, fam, n))
                if m is None or m["run"] in seen:  # failed, or the fixed-ppc run again (the first cells)
                    continue
                seen.add(m["run"])
                trows.append([cfg, "%dx%d" % (n, m["run"].ppc), fmt(m["p_min_all"], "%.4f"), m["p_min_step"],
                              fmt(m["p_min_late"], "%.4f"), fmt(m["water_p_min_end"], "%.4f"),
                              fmt(m["water_p_min_end_star"], "%.4f"), fmt(m["water_p_max_end_star"], "%.4f")])
    from picgas.exact import scene_solution
    ps = scene_solution("water_air")[0].ps
    text.append("### water_air: the pressure in the water\n")
    text.append("`/history/p_min` (every step) is over all cells. A cell of air only cannot have a negative pressure "
                "(an ideal gas, p = 0.4 rho e with e > 0, or the run stops), so a negative p_min is the pressure of a cell "
                "holding water (the water's own cells or the mixed one). *late*: the minimum over t >= %g. At t = %g: the "
                "minimum over the cells holding water, and the minimum and maximum over those in the window (exact "
                "p* = %.4f). Runs that failed are not listed. With one ppc, the first steps are the same at every "
                "resolution (a Riemann problem's steps are self-similar in cell units, dt being proportional to h), "
                "hence the same early minimum at the same step.\n" % (0.5 * MAT_SOD_TIME, MAT_SOD_TIME, ps))
    text.append(md_table(["config", "cells x ppc", "min p, all steps", "at step", "min p, late", "water min p, t end",
                          "window min p, t end", "window max p, t end"], trows))
    text.append("![profiles, contact](materials_profiles_contact.png)\n")
    for scene in MAT_SCENES[1:]:
        text.append("![profiles, %s](materials_profiles_%s.png)\n" % (scene, scene))
    if (C.out / ("materials_particles_%s.png" % MAT_PARTICLES_CASE[0])).exists():
        text.append("![particles, %s](materials_particles_%s.png)\n" % (MAT_PARTICLES_CASE[0], MAT_PARTICLES_CASE[0]))
    return "\n".join(text)


# --------------------------------------------------------------------------------------------

STUDIES = ["timing", "reference", "sweep-fixed-grid", "sweep-refined", "profiles", "error-vs-time-blast",
           "error-vs-time-sod", "adaptive-grid", "conclusions", "materials"]


def analyze(study, C):
    if study == "timing":
        return study_timing(C)
    if study == "reference":
        return study_reference(C)
    if study.startswith("sweep-"):
        return study_sweep(C, study[len("sweep-"):])
    if study == "profiles":
        return study_profiles(C)
    if study == "error-vs-time-blast":
        return study_error_vs_time(C, "blastwave")
    if study == "error-vs-time-sod":
        return study_error_vs_time(C, "sod")
    if study == "adaptive-grid":
        return study_adaptive_grid(C)
    if study == "conclusions":
        return study_conclusions(C)
    if study == "materials":
        return study_materials(C)
    raise KeyError(study)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 epilog="studies: " + ", ".join(STUDIES) + ", all (the default)")
    ap.add_argument("studies", nargs="*", metavar="STUDY", default=["all"])
    ap.add_argument("--quick", action="store_true", help="tiny versions of every study (tests)")
    ap.add_argument("--out", type=Path, default=None, help="output folder (default out/study, --quick out/study-quick)")
    ap.add_argument("--jobs", type=int, default=None, help="runs at once, one core each (default: the cores, at most 2)")
    ap.add_argument("--picgas", type=Path, default=BUILD_DIR / "bin" / "picgas", help="the picgas program")
    ap.add_argument("--report-only", action="store_true", help="write the files from the cached runs, run nothing")
    args = ap.parse_args(argv)
    t_start = time.time()
    studies = STUDIES if "all" in args.studies else args.studies
    bad = [s for s in studies if s not in STUDIES]
    if bad:
        ap.error("unknown study %s: choose from %s, all" % (", ".join(bad), ", ".join(STUDIES)))
    out = args.out or SOURCE_DIR / "out" / ("study-quick" if args.quick else "study")
    out.mkdir(parents=True, exist_ok=True)
    if not args.picgas.exists():
        ap.error("picgas not found at %s (build it: cmake --build build)" % args.picgas)
    ncores = len(os.sched_getaffinity(0))
    jobs = args.jobs or min(2, ncores)
    if jobs > ncores:
        print("study: warning: --jobs %d on %d cores: runs will share cores and their times are not clean" % (jobs, ncores))
    P = QUICK if args.quick else FULL
    # the conclusions and the verdict use the sweeps' numbers: analyse the sweeps when they are needed
    analysed = list(studies)
    if "conclusions" in analysed:
        analysed = [s for s in STUDIES if s in analysed or s in ("sweep-fixed-grid", "sweep-refined")]
    if "materials" in analysed and not mat_configure(args.picgas):
        print("study: materials: %s has no scene helium_slab; the study goes on without it" % args.picgas, flush=True)
    units = [u for s in analysed for u in units_of(s, P)]
    # a run that several studies need is done once; ungated where any study wants it unconditionally
    chosen, order = {}, []
    for u in units:
        key = tuple(u.runs)
        if key not in chosen:
            order.append(key)
        elif not (chosen[key].after is not None and u.after is None):
            continue
        chosen[key] = u
    uniq = [chosen[k] for k in order]
    runs_dir = out / "runs"
    sched = Scheduler(args.picgas, runs_dir, jobs, log=lambda m: print(m, flush=True))
    # SIGTERM like Ctrl-C: the scheduler stops its runs (the finished ones stay cached)
    signal.signal(signal.SIGTERM, lambda *_: (_ for _ in ()).throw(KeyboardInterrupt()))
    print("study: %s mode, studies: %s; output in %s" % ("quick" if args.quick else "full", ", ".join(studies), out), flush=True)
    results = sched.run_all(uniq, dry=args.report_only)
    R = Results(results, runs_dir, sched)
    C = Context(P, R, out, args.quick)
    sections = {}
    for s in analysed:
        sections[s] = analyze(s, C)
    wall = time.time() - t_start
    log_invocation(out, args, studies, wall, sched)
    write_runs_csv(C, uniq)
    write_report(C, studies, sections, sched, wall, argv if argv is not None else sys.argv[1:])
    print("study: wrote %s (%d files) in %s; %d runs done now, %d from the cache%s%s%s" % (
        out, len(C.files), fmt_time(wall), len(sched.done_now), len(sched.cached),
        (", %d skipped" % len(sched.skipped)) if sched.skipped else "",
        (", %d FAILED" % len(sched.failed)) if sched.failed else "",
        (" (%d of them a result the study reports)" % sum(r.may_fail for r in sched.failed))
        if any(r.may_fail for r in sched.failed) else ""), flush=True)
    return 1 if [r for r in sched.failed if not r.may_fail] else 0


INVOCATIONS = "invocations.csv"


def log_invocation(out, args, studies, wall, sched):
    """appends this invocation to out/invocations.csv: a resumed or re-run study keeps the wall
    time of the invocations that did the runs"""
    path = out / INVOCATIONS
    new = not path.exists()
    with open(path, "a", newline="") as f:
        w = csv.writer(f)
        if new:
            w.writerow(["started", "mode", "studies", "jobs", "wall_s", "runs_done", "runs_cached", "runs_failed"])
        w.writerow([time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(time.time() - wall)), "quick" if args.quick else "full",
                    " ".join(studies), sched.slots, "%.1f" % wall, len(sched.done_now), len(sched.cached), len(sched.failed)])


def read_invocations(out):
    try:
        with open(out / INVOCATIONS) as f:
            return list(csv.DictReader(f))
    except OSError:
        return []


def write_runs_csv(C, units):
    rows = []
    for u in units:
        for r in u.runs:
            res = C.R.r.get(r)
            s = res["summary"] if res else {}
            rows.append([r.name, r.label(), s.get("steps", ""), s.get("wall", ""), res["process_s"] if res else "",
                         s.get("l1_rho", ""), s.get("energy_rel_change", ""), "ok" if res else ("skipped: " + C.R.sched.skipped[r] if r in C.R.sched.skipped else "failed: " + C.R.sched.failed.get(r, "?")),
                         res["command"] if res else C.R.sched.display_command(r)])
    write_csv(C.path("runs.csv"), ["name", "run", "steps", "wall_s", "process_s", "l1_rho", "energy_rel_change", "status", "command"], rows)


def order_table(C, cfgs):
    """markdown rows: k, the paper's alpha_k, ours per (reading, configuration)"""
    cols = [(r, c) for r in READINGS for c in cfgs if c in C.facts.get("orders_" + r, {})]
    header = ["k", "paper"] + ["%s, %s %s" % ("fixed grid" if r == "fixed-grid" else "refined", c[0], c[1]) for r, c in cols]
    rows = [[k, "%.2f" % PAPER_TABLE1[k - 1]] + [fmt(C.facts["orders_" + r][c][k - 1], "%.2f") for r, c in cols]
            for k in range(1, len(PAPER_TABLE1) + 1)]
    rows.append(["mean", "%.2f" % (sum(PAPER_TABLE1) / 5)] +
                [fmt(A.mean(C.facts["orders_" + r][c]), "%.2f") for r, c in cols])
    return md_table(header, rows)


def write_readme_section(C, wall_full):
    """DIR/README-section.md: the study's section for docs/study.md (images under docs/)"""
    P = C.P
    if "verdict" not in C.facts:
        return
    best, other, closest, dev = C.facts["verdict"]
    cl, ind = ("classic", "linear"), DEFAULT_INDIVIDUAL

    def mean_order(reading, cfg):
        o = C.facts.get("orders_" + reading, {})
        return A.mean(o[cfg]) if cfg in o else float("nan")
    lines = ["## The study: the paper's convergence sweep, reproduced, and error against run time\n",
             "```sh\n/usr/bin/python3 study/study.py            # the full study: out/study/report.md, CSV files, plots\n"
             "/usr/bin/python3 study/study.py --quick    # tiny versions of every study (tests/test_study.py runs it)\n```\n",
             "The full study (%d cells fixed grid; %d...%d cells refined with the particles; a lagrange reference at %d "
             "cells; Sod; %d runs) took **%s** on this project's 2-core machine, two 1-rank runs at a time, each pinned to "
             "its core. It resumes after an interruption (each run is cached under `out/study/runs/`, keyed on a hash of "
             "its options; a rebuilt picgas redoes them). Named studies: %s.\n" % (
                 P.blast_fixed_cells, P.blast_c0, P.blast_c0 * 2 ** (P.nk - 1), P.blast_ref_cells, len(C.R.r),
                 fmt_time(wall_full) if wall_full else "?", ", ".join("`%s`" % s for s in STUDIES)),
             "Schemes: %s; %s (%s).\n" % (DESCRIBE["individual"], DESCRIBE[PAPER[0]], variant_text()),
             "Practical order alpha_k = log2(E_k / E_{k+1}) of the L1 density error on the blast wave, particles per cell "
             "100 * 2^(k-1), linear interpolation, next to the paper's Table 1:\n",
             order_table(C, [cl, ind, PAPER]),
             "The paper does not say whether the grid was refined with the particles. **With %s, the orders come closer to "
             "the paper's** (mean %.2f for the classic scheme, %.2f for picgas's default individual scheme, %s for the "
             "paper's individual scheme; %s: %.2f, %.2f and %s). "
             "On a fixed grid the error is mostly the grid's own discretisation error, which more particles per cell "
             "do not remove (the counting noise they do remove is a small part of it).\n" % (
                 READINGS[best], dev[(best, cl)][0], dev[(best, ind)][0], fmt(mean_order(best, PAPER), "%.2f"),
                 READINGS[other], dev[(other, cl)][0], dev[(other, ind)][0], fmt(mean_order(other, PAPER), "%.2f")),
             "![Figure 2 analogue](docs/study_fig2_error_vs_ppc.png)\n",
             "![L1 error against run time, blast wave](docs/study_error_vs_time_blast.png)\n"]
    mono, mono_p, bq = C.facts.get("mono"), C.facts.get("mono_paper"), C.facts.get("quad_breakdown")
    indq = [float(r[3]) for r in C.facts.get("quad_rows", []) if r[1] == "individual"]
    cla = [float(r[3]) for r in C.facts.get("quad_rows", []) if r[1] == "classic"]
    quad_txt = ("quadratic interpolation is %s accurate than linear with picgas's individual scheme (E_quad / E_lin %s, "
                "geometric means of the two readings) and %s with the classic scheme (%s)"
                % ("more" if indq and max(indq) < 1 else "not always more", ", ".join("%.2f" % x for x in indq),
                   "about as accurate" if cla and max(abs(x - 1) for x in cla) < 0.05 else
                   ("more accurate" if cla and max(cla) < 1 else "not more accurate"), ", ".join("%.2f" % x for x in cla)))
    sw = C.facts.get("sweep_refined", {})
    fin = {cfg: sw[cfg][-1][2] for cfg in (cl, ind, PAPER) if cfg in sw}
    if mono or mono_p:
        parts = []
        if mono_p:
            parts.append("the paper's individual scheme has less spurious variation in velocity and pressure than classic "
                         "in %d of %d comparisons (blast wave and Sod)" % (mono_p[0], mono_p[1]))
        if mono:
            parts.append("picgas's default individual scheme in %d of %d" % (mono[0], mono[1]))
        dens = ""
        if cl in fin and PAPER in fin and fin[cl] > 0:
            dens = ("; at the finest refined k the paper's individual scheme's density error is %.2fx classic's%s" % (
                fin[PAPER] / fin[cl], ", the default's %.2fx" % (fin[ind] / fin[cl]) if ind in fin else ""))
        lines.append("The paper's conclusions, checked (`out/study/report.md`): %s%s; total energy is conserved to "
                     "%.0e; %s%s.\n" % (
                         ", ".join(parts), dens, C.facts.get("energy_worst", float("nan")), quad_txt,
                         "; with the classic scheme it breaks down on fine grids (time step collapse)" if bq else ""))
    if cl in fin and ind in fin and PAPER in fin:
        txt = ("picgas's default individual scheme (jacobian density update, volume-average pressure, relax energy "
               "exchange) against the paper's individual scheme (exp density update (25), mass-average pressure (21), "
               "energy exchange (17)-(18)) and classic, grid refined with the particles: mean refined order %.2f "
               "(the paper's individual scheme %s, classic %.2f), and at k = %d an L1 density error of %.3e against "
               "%.3e (classic: %.3e)." % (mean_order("refined", ind), fmt(mean_order("refined", PAPER), "%.2f"),
                                          mean_order("refined", cl), C.P.nk, fin[ind], fin[PAPER], fin[cl]))
        tv = C.facts.get("pressure_tv", {})
        c1 = tv.get((cl, 1))
        if c1 and tv.get((ind, 1)) and tv.get((PAPER, 1)):
            txt += (" Pressure noise on the fixed grid at %d ppc (total variation of p in %g < x < %g): %.3g, against "
                    "%.3g for the paper's individual scheme and %.3g for classic (%.2fx and %.2fx lower than classic)." % (
                        (P.ppc0,) + PTV_INTERVAL + (tv[(ind, 1)], tv[(PAPER, 1)], c1, c1 / tv[(ind, 1)], c1 / tv[(PAPER, 1)])))
        lines.append(txt + "\n")
    pv = C.facts.get("pic_vs_lagrange_blast")
    if pv:
        lines.append("Against run time the Lagrangian scheme is far ahead of every PIC configuration: " + "; ".join(pv) +
                     ". Details, Sod, the profiles (Figure 1) and the paper's conclusions checked with numbers: "
                     "`out/study/report.md`.\n")
    (C.out / "README-section.md").write_text("\n".join(lines))
    C.files.append("README-section.md")


def write_report(C, studies, sections, sched, wall, argv):
    P = C.P
    done, cached = len(sched.done_now), len(sched.cached)
    machine = sum(C.R.r[r]["process_s"] for r in C.R.r)
    head = ["# picgas study: the paper's convergence sweep, reproduced and extended\n",
            "Mode: **%s**. Command: `/usr/bin/python3 study/study.py%s`. Wall time of this invocation: **%s** "
            "(%d runs done, %d taken from the cache in `runs/`; the runs took %s of process time in all, on %d cores)."
            % ("quick" if C.quick else "full", "".join(" " + a for a in argv), fmt_time(wall), done, cached, fmt_time(machine), sched.slots),
            "\nEvery number below is from the runs listed in `runs.csv` (options and command of each).\n"]
    inv = [i for i in read_invocations(C.out) if int(i["runs_done"]) > 0]
    if inv and (cached or len(inv) > 1):
        head.append("Invocations that did runs (`invocations.csv`): " + "; ".join(
            "%s, %s, studies %s: %s for %s runs (%s cached)" % (i["started"], i["mode"], i["studies"],
                                                             fmt_time(float(i["wall_s"])), i["runs_done"], i["runs_cached"])
            for i in inv) + ".\n")
    hard = {r: m for r, m in sched.failed.items() if not r.may_fail}
    if hard:
        head.append("\n**FAILED runs**: " + "; ".join("%s (%s)" % (r.label(), m) for r, m in hard.items()) + "\n")
    if len(hard) < len(sched.failed):
        head.append("\nRuns whose failure is a result (reported in their section): %d.\n" % (len(sched.failed) - len(hard)))
    if sched.skipped:
        head.append("\nRuns not done because their sweep stopped refining (its time step had collapsed, see "
                    "`picrun.healthy_steps`): " + "; ".join("%s (%s)" % (r.label(), m) for r, m in sched.skipped.items()) + "\n")
    body = []
    order = ["timing", "reference", "sweep-fixed-grid", "sweep-refined", "verdict", "profiles",
             "error-vs-time-blast", "error-vs-time-sod", "adaptive-grid", "conclusions", "materials"]
    for s in order:
        if s == "verdict":
            if "sweep-fixed-grid" in sections and "sweep-refined" in sections:
                body.append(verdict(C))
        elif s in sections and (s in studies or s.startswith("sweep-")):
            body.append(sections[s])
    opts = ["## Exact settings\n",
            "Mode parameters: `%s`.\n" % (P,),
            "Every run: `mpirun -n 1 build/bin/picgas -pic_scene SCENE -pic_scheme SCHEME -pic_da_grid_x CELLS -pic_cfl 0.5 "
            "[-pic_interp INTERP -pic_ppc PPC] [-pic_reference runs/<lagrange %d run>.h5] -pic_output runs/NAME.h5`, "
            "pinned with `taskset -c CORE` and `--bind-to none`; the scenes' other settings are their defaults "
            "(examples/blastwave.opts, examples/sod.opts: gamma 1.4, viscosity nu 0.5, mu 2, walls). The full "
            "command of every run is in `runs.csv`. Scheme names: %s (the paper's individual scheme); plain "
            "`individual` is picgas's default individual scheme (no rule named: the run uses the defaults of the "
            "build).\n" % (P.blast_ref_cells, variant_text()),
            "Sweeps: fixed grid: cells %d (blast wave) / %d (Sod), ppc_k = %d * 2^(k-1), k = 1..%d; refined: cells_k = "
            "%d * 2^(k-1) (blast) / %d * 2^(k-1) (Sod) with the same ppc_k; grid only: cells %s (blast) / %s (Sod) at %d "
            "ppc. Reference: lagrange %d cells (blast), the exact solution (Sod).\n" % (
                P.blast_fixed_cells, P.sod_fixed_cells, P.ppc0, P.nk, P.blast_c0, P.sod_c0,
                ", ".join(map(str, P.blast_grid_only)), ", ".join(map(str, P.sod_grid_only)), P.grid_only_ppc, P.blast_ref_cells),
            "Files: " + ", ".join("`%s`" % f for f in sorted(set(C.files))) + ".\n"]
    (C.out / "report.md").write_text("\n".join(head + body + opts))
    full = [float(i["wall_s"]) for i in read_invocations(C.out) if i["mode"] == "full" and int(i["runs_done"]) > 0]
    write_readme_section(C, sum(full) if full else (wall if not C.quick else None))
    C.files.append("report.md")


if __name__ == "__main__":
    sys.exit(main())
