#!/usr/bin/python3
"""picgas benchmark: particle throughput against the memory-bandwidth bound, in one run.

For each case CELLSxPPC[:STEPS] (default: 400x3200 to the final time t = 0.038, 4000x3200 for
100 steps, and the few-particles cases 1600x10 and 3200x10 to the final time, where a user
gets a given accuracy soonest) and each rank count (default 1 and 2) this runs

    mpirun -n P build/bin/picgas -pic_scene blastwave -pic_da_grid_x CELLS -pic_ppc PPC
           -pic_scheme individual -pic_interp linear [-pic_ts_max_steps STEPS]
           -pic_balance_interval K -pic_balance_threshold T -log_view :LOGFILE

reads the summary line ("picgas: key=value ...") and the -log_view file, and right after it
measures the memory bandwidth with build/bin/picgas-triad on arrays as large as one rank's
particle data (particles / P x --bytes-per-particle). For P ranks it runs P triads at once, one
per core (mpirun -n P, all started at the same instant and timed in the same window) and sums
them. The bound on the throughput is that bandwidth divided by --bytes-per-step (the bytes a
particle step moves), and the table shows which fraction of it picgas reached, the speed-up
over one rank, the peak resident memory (the largest rank's) and, from -log_view, the share of
the step spent in migration (the neighbour exchange and the bookkeeping of the particles that
move, stage "PIC migrate"), in load balancing (stage "PIC balance"), in ghost exchanges of the
grid (events VecScatterBegin + VecScatterEnd, largest rank) and waiting at the exchange for a
neighbour whose particle pass took longer (stage "PIC wait": the load imbalance in time).
Per case it prints ns per particle-step and ns per cell-step (wall time times ranks over
particle-steps or cell-steps) and the grid's ns per cell-step: the stages "PIC deposit", "PIC
Euler" and "PIC solve" (cell state, ghost exchanges, Euler stage, time step: everything but the
particle pass and the migration) over cell-steps. -log_view's own cost is in these numbers (a few
tenths of a microsecond per event).

--weak CELLSxPPC:STEPS adds a weak-scaling pair: CELLS cells on one rank and 2 x CELLS cells
on two, the same particles per rank and the same number of steps.

The triad counts 24 bytes per element (no write-allocate), as STREAM does; --bytes-per-step
is counted the same way.

Timings are never run oversubscribed: a rank count larger than the number of cores this
process may use is skipped, and Open MPI's oversubscribe setting is removed from the
environment of the timed runs.

Run with Debian's /usr/bin/python3 (numpy is not needed). Exit status: 0 on success, 1 if
picgas or picgas-triad failed, 2 for bad arguments.
"""
import argparse
import csv
import math
import os
import re
import shlex
import subprocess
import sys
import tempfile
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def die(msg, code=1):
    print(f"bench: error: {msg}", file=sys.stderr)
    sys.exit(code)


def resolve_build(d):
    """A relative --build is taken from the current directory if it exists there, else from the repo root."""
    if os.path.isabs(d) or os.path.isdir(d):
        return os.path.abspath(d)
    return os.path.join(REPO, d)


def mpi_env():
    env = dict(os.environ)
    # Timed runs must never be oversubscribed: drop whatever allows it.
    for k in ("OMPI_MCA_rmaps_base_oversubscribe", "OMPI_MCA_rmaps_base_no_oversubscribe"):
        env.pop(k, None)
    if os.geteuid() == 0:
        env["OMPI_ALLOW_RUN_AS_ROOT"] = "1"
        env["OMPI_ALLOW_RUN_AS_ROOT_CONFIRM"] = "1"
    return env


def mpirun(nranks):
    # One rank per core, as for the picgas runs themselves.
    return ["mpirun", "-n", str(nranks), "--bind-to", "core", "--map-by", "core"]


def parse_kv(line, prefix):
    """Parse 'prefix: k=v k=v ...' into a dict of strings."""
    out = {}
    for tok in line[len(prefix):].split():
        if "=" in tok:
            k, v = tok.split("=", 1)
            out[k] = v
    return out


def parse_case(text, what):
    m = re.fullmatch(r"\s*(\d+)x(\d+)(?::(\d+))?\s*", text)
    if not m:
        die(f"bad {what} '{text}': expected CELLSxPPC or CELLSxPPC:STEPS", 2)
    cells, ppc, steps = int(m.group(1)), int(m.group(2)), (int(m.group(3)) if m.group(3) else None)
    if cells < 2 or ppc < 1 or (steps is not None and steps < 1):
        die(f"bad {what} '{text}': need cells >= 2, ppc >= 1, steps >= 1", 2)
    return cells, ppc, steps


def parse_log_view(path):
    """From a PETSc -log_view file: {stage name: average time} from "Summary of Stages" and
    {event name: summed max time over the time-stepping stages} (the "PIC ..." stages but
    output; set-up and output, in other stages, are not part of a step)."""
    stages, events = {}, {}
    with open(path) as f:
        text = f.read()
    part = text.split("Summary of Stages:", 1)
    if len(part) == 2:
        for ln in part[1].splitlines()[2:]:
            m = re.match(r"^\s*\d+:\s+(.+?):\s+([0-9.eE+-]+)\s+[0-9.]+%", ln)
            if not m:
                if ln.strip() == "":
                    break
                continue
            stages[m.group(1).strip()] = float(m.group(2))
    stage = None
    for ln in text.splitlines():
        m = re.match(r"^--- Event Stage \d+: (.+?)\s*$", ln)
        if m:
            stage = m.group(1)
            continue
        if not stage or not stage.startswith("PIC ") or stage == "PIC output":
            continue
        tok = ln.split()
        if len(tok) > 5 and re.fullmatch(r"[A-Za-z][A-Za-z0-9_]*", tok[0]) and re.fullmatch(r"\d+", tok[1]):
            try:
                t = float(tok[3])
            except ValueError:
                continue
            events[tok[0]] = events.get(tok[0], 0.0) + t
    return stages, events


def run(cmd, env, what):
    print("bench: running " + " ".join(shlex.quote(c) for c in cmd), file=sys.stderr, flush=True)
    t0 = time.monotonic()
    p = subprocess.run(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    elapsed = time.monotonic() - t0
    if p.returncode != 0:
        sys.stderr.write(p.stdout)
        sys.stderr.write(p.stderr)
        die(f"{what} failed with exit status {p.returncode}")
    return p, elapsed


def run_picgas(args, picgas, nranks, cells, ppc, steps, env, logfile):
    cmd = mpirun(nranks) + [
        picgas,
        "-pic_scene", "blastwave",
        "-pic_scheme", args.scheme,
        "-pic_interp", args.interp,
        "-pic_da_grid_x", str(cells),
        "-pic_ppc", str(ppc),
        "-pic_balance_interval", str(args.balance_interval),
        "-pic_balance_threshold", str(args.balance_threshold),
        "-log_view", ":" + logfile,
    ]
    if steps is not None:
        cmd += ["-pic_ts_max_steps", str(steps)]
    cmd += args.picgas_options
    p, elapsed = run(cmd, env, "picgas")
    lines = [ln for ln in p.stdout.splitlines() if ln.startswith("picgas:")]
    if len(lines) != 1:
        sys.stderr.write(p.stdout)
        sys.stderr.write(p.stderr)
        die(f"picgas printed {len(lines)} summary lines, expected exactly one")
    kv = parse_kv(lines[0], "picgas:")
    for k in ("cells", "ppc", "ranks", "steps", "wall", "peak_rss_mb"):
        if k not in kv:
            die(f"summary line lacks {k}=: {lines[0]}")
    return kv, lines[0], elapsed


def run_triad(triad, nranks, bytes_per_rank, seconds, env):
    """P triads at once, started at the same realtime instant; returns (sum of GB/s, list of GB/s)."""
    margin = 1.5 + 3.0 * bytes_per_rank / 1e9  # process start-up + first touch + warm-up
    for attempt in range(3):
        start = time.time() + margin
        cmd = mpirun(nranks) + [triad, "--sync-start", f"{start:.6f}", "--duration", f"{seconds:g}", str(int(bytes_per_rank))]
        print("bench: running " + " ".join(shlex.quote(c) for c in cmd), file=sys.stderr, flush=True)
        p = subprocess.run(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        if p.returncode == 0:
            break
        if "late for --sync-start" in p.stderr and attempt < 2:
            margin *= 2
            print(f"bench: a triad was late for the common start, retrying with {margin:.1f} s margin", file=sys.stderr)
            continue
        sys.stderr.write(p.stdout)
        sys.stderr.write(p.stderr)
        die(f"picgas-triad failed with exit status {p.returncode}")
    rates = []
    for ln in p.stdout.splitlines():
        if ln.startswith("triad:"):
            kv = parse_kv(ln, "triad:")
            rates.append(float(kv["GB/s"]))
    if len(rates) != nranks:
        sys.stderr.write(p.stdout)
        die(f"expected {nranks} triad lines, got {len(rates)}")
    return sum(rates), rates


GRID_STAGES = ("PIC deposit", "PIC Euler", "PIC solve")


def shares(stages, events):
    """Percent of the time stepping (the PIC stages) in migration, balancing and ghost exchange."""
    step_stages = [s for s in stages if s.startswith("PIC ") and s != "PIC output"]
    total = sum(stages[s] for s in step_stages)
    if total <= 0:
        return float("nan"), float("nan"), float("nan"), {}
    ghost = events.get("VecScatterBegin", 0.0) + events.get("VecScatterEnd", 0.0)
    pct = {s: 100.0 * stages[s] / total for s in step_stages}
    return pct.get("PIC migrate", 0.0), pct.get("PIC balance", 0.0), 100.0 * ghost / total, pct


def lagrange_pair(args, picgas, vnr, env):
    """picgas's lagrange scheme and the plain C code picgas-vnr on the same zones, alternating,
    best of --repeat each: the wall time of the solve (picgas's wall=, which leaves out set-up and
    output; picgas-vnr's wall= times its time loop only), the steps and ns per zone-step."""
    if not os.access(vnr, os.X_OK):
        die(f"{vnr} not found or not executable (build first)")
    n = args.lagrange
    # the same coefficients and CFL on both sides (the blast wave's defaults, spelled out)
    cmds = {"lagrange": (mpirun(1) + [picgas, "-pic_scene", "blastwave", "-pic_scheme", "lagrange", "-pic_da_grid_x", str(n),
                                      "-pic_cfl", "0.5", "-pic_visc_linear", "0.5", "-pic_visc_quadratic", "2",
                                      "-pic_output", "none"] + args.picgas_options, "picgas:"),
            "vnr": ([vnr, "--cells", str(n), "--cfl", "0.5", "--nu", "0.5", "--mu", "2"], "vnr:")}
    best = {k: None for k in cmds}
    for i in range(args.repeat):
        for k, (cmd, prefix) in cmds.items():  # alternating
            p, _ = run(cmd, env, k)
            line = [ln for ln in p.stdout.splitlines() if ln.startswith(prefix)]
            if len(line) != 1:
                die(f"{k} printed {len(line)} summary lines, expected exactly one")
            kv = parse_kv(line[0], prefix)
            print(line[0], flush=True)
            if best[k] is None or float(kv["wall"]) < float(best[k]["wall"]):
                best[k] = kv
    lg, vn = best["lagrange"], best["vnr"]
    tl, tv = float(lg["wall"]), float(vn["wall"])
    print()
    print(f"lagrange scheme against the plain C code, blast wave, {n} zones, one rank, best of {args.repeat} each:")
    for name, kv, t in (("picgas lagrange", lg, tl), ("picgas-vnr", vn, tv)):
        st = int(kv["steps"])
        print(f"  {name:16s} steps {st:7d}  wall {t:8.3f} s  ns per zone-step {1e9 * t / (n * st):6.2f}")
    print(f"  time ratio lagrange / plain C: {tl / tv:.2f}")
    print()


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 epilog="Extra picgas options may follow '--'.")
    ap.add_argument("--build", default="build", help="build directory with bin/picgas and bin/picgas-triad (default: build)")
    ap.add_argument("--cases", default="400x3200,4000x3200:100,1600x10,3200x10",
                    help="comma-separated CELLSxPPC[:STEPS] (no STEPS: run to t = 0.038); default 400x3200,4000x3200:100")
    ap.add_argument("--ranks", default="1,2", help="comma-separated rank counts (default 1,2)")
    ap.add_argument("--weak", default=None, metavar="CELLSxPPC:STEPS",
                    help="also a weak-scaling pair: CELLS cells on 1 rank, 2 x CELLS on 2 (e.g. 400x3200:300)")
    ap.add_argument("--scheme", default="individual", choices=["individual", "classic"])
    ap.add_argument("--interp", default="linear", choices=["linear", "quadratic"])
    ap.add_argument("--balance-interval", type=int, default=20, help="-pic_balance_interval of the runs (default 20, the program's default; 0: off)")
    ap.add_argument("--balance-threshold", type=float, default=1.03, help="-pic_balance_threshold of the runs (default 1.03, the program's default)")
    # Defaults from the data layout (src/schemes/pic/particle.c): the step touches x, m, u, e and, for the
    # individual scheme, rho (8 B each); DMSwarm adds its id (8 B) and rank (4 B) fields.
    # Per particle step the fused pass reads x m e [rho] and writes x u e [rho]: counted as the
    # triad counts (no write-allocate), individual 32 + 32 = 64 B, classic 24 + 24 = 48 B.
    ap.add_argument("--bytes-per-particle", type=float, default=None,
                    help="bytes of stored particle data per particle; sizes the triad arrays "
                         "(default 52 individual, 44 classic)")
    ap.add_argument("--bytes-per-step", type=float, default=None,
                    help="bytes moved per particle step, counted as the triad counts "
                         "(default 64 individual, 48 classic)")
    ap.add_argument("--write-allocate-bytes", type=float, default=8.0,
                    help="bytes per particle step that a write-back cache also reads because a field is "
                         "written without being read (u: 8); used only for the bus-traffic fraction")
    ap.add_argument("--triad-seconds", type=float, default=1.0, help="length of each triad timing window (default 1)")
    ap.add_argument("--repeat", type=int, default=1, help="picgas runs per case and rank count; the fastest is kept (default 1)")
    ap.add_argument("--csv", default=None, metavar="FILE", help="also write the table as CSV")
    ap.add_argument("--log-dir", default=None, metavar="DIR", help="keep the -log_view files here (default: a temporary directory)")
    ap.add_argument("--lagrange", type=int, default=0, metavar="ZONES",
                    help="also the lagrange scheme on ZONES zones (one rank, to t = 0.038) beside build/bin/picgas-vnr, "
                         "the plain C code of the same scheme, viscosity and time-step rule, alternating, best of --repeat "
                         "each, and their ratio (0: off, the default; 3200 is issue 16's case)")
    ap.add_argument("picgas_options", nargs="*", help=argparse.SUPPRESS)
    args = ap.parse_args()

    if args.repeat < 1 or args.balance_interval < 0 or args.balance_threshold < 1:
        die("--repeat must be >= 1, --balance-interval >= 0, --balance-threshold >= 1", 2)
    if args.lagrange != 0 and args.lagrange < 2:
        die("--lagrange needs at least 2 zones (0: off)", 2)
    if args.bytes_per_particle is None:
        args.bytes_per_particle = 52.0 if args.scheme == "individual" else 44.0
    if args.bytes_per_step is None:
        args.bytes_per_step = 64.0 if args.scheme == "individual" else 48.0
    if args.bytes_per_particle <= 0 or args.bytes_per_step <= 0 or args.triad_seconds <= 0:
        die("--bytes-per-particle, --bytes-per-step and --triad-seconds must be > 0", 2)
    try:
        ranks = [int(r) for r in args.ranks.split(",") if r.strip()]
    except ValueError:
        die(f"bad --ranks '{args.ranks}'", 2)
    if not ranks or min(ranks) < 1:
        die(f"bad --ranks '{args.ranks}'", 2)
    runs = []  # (label, cells, ppc, steps, ranks)
    for c in args.cases.split(","):
        if c.strip():
            cells, ppc, steps = parse_case(c, "--cases entry")
            runs += [("strong", cells, ppc, steps, P) for P in ranks]
    if args.weak:
        cells, ppc, steps = parse_case(args.weak, "--weak")
        if steps is None:
            die("--weak needs a fixed number of steps: CELLSxPPC:STEPS", 2)
        runs += [("weak", cells, ppc, steps, 1), ("weak", 2 * cells, ppc, steps, 2)]

    build = resolve_build(args.build)
    picgas = os.path.join(build, "bin", "picgas")
    triad = os.path.join(build, "bin", "picgas-triad")
    for exe in (picgas, triad):
        if not os.access(exe, os.X_OK):
            die(f"{exe} not found or not executable (build first: cmake -S . -B build && cmake --build build)")

    try:
        ncores = len(os.sched_getaffinity(0))
    except AttributeError:
        ncores = os.cpu_count() or 1
    env = mpi_env()
    logdir = args.log_dir or tempfile.mkdtemp(prefix="picgas-bench-")
    os.makedirs(logdir, exist_ok=True)

    rows, stage_tables = [], []
    for label, cells, ppc, steps, P in runs:
        if P > ncores:
            print(f"bench: skipping ranks={P}: only {ncores} cores here and timings are never oversubscribed", file=sys.stderr)
            continue
        if P > cells:
            print(f"bench: skipping ranks={P}: more ranks than cells", file=sys.stderr)
            continue
        best = None
        for i in range(args.repeat):
            logfile = os.path.join(logdir, f"log_{label}_{cells}x{ppc}_{steps or 'full'}_np{P}_{i}.txt")
            kv, line, _elapsed = run_picgas(args, picgas, P, cells, ppc, steps, env, logfile)
            print(line, flush=True)
            if best is None or float(kv["wall"]) < float(best[0]["wall"]):
                best = (kv, logfile)
        kv, logfile = best
        nsteps, wall = int(kv["steps"]), float(kv["wall"])
        if int(kv["ranks"]) != P:
            die(f"picgas reports ranks={kv['ranks']}, expected {P}")
        particles = cells * ppc
        rate = float(kv["particle_steps_per_s"]) if "particle_steps_per_s" in kv else particles * nsteps / wall
        bytes_per_rank = math.ceil(particles / P) * args.bytes_per_particle
        gbs, parts = run_triad(triad, P, bytes_per_rank, args.triad_seconds, env)
        bound = gbs * 1e9 / args.bytes_per_step
        stages, events = parse_log_view(logfile)
        mig, bal, ghost, pct = shares(stages, events)
        # the grid's work per cell and step: everything but the particle pass and its migration
        # (the stages deposit, Euler and solve: the cell state, ghosts, the time step)
        grid_s = sum(stages.get(st, 0.0) for st in GRID_STAGES)
        wait = pct.get("PIC wait", 0.0)
        stage_tables.append((label, cells, ppc, nsteps, P, pct, ghost))
        rows.append({
            "kind": label, "ranks": P, "cells": cells, "ppc": ppc, "particles": particles, "steps": nsteps,
            "wall_s": wall, "particle_steps_per_s": rate, "triad_bytes_per_rank": int(bytes_per_rank),
            "triad_GBps": gbs, "triad_GBps_per_rank": " ".join(f"{g:.2f}" for g in parts),
            "bound_particle_steps_per_s": bound, "fraction_of_bound": rate / bound,
            # the same with what the memory bus really carries: the triad's write-allocated
            # array (32 B per 24 counted) and the particle field written without being read
            "fraction_bus": rate * (args.bytes_per_step + args.write_allocate_bytes) / (gbs * 1e9 * 32.0 / 24.0),
            "speedup_vs_1_rank": float("nan"), "peak_rss_mb_per_rank": float(kv["peak_rss_mb"]),
            "migrate_pct": mig, "balance_pct": bal, "ghost_pct": ghost, "wait_pct": wait,
            "repartitions": int(kv.get("repartitions", 0)),
            "ns_per_particle_step": 1e9 / rate * P, "ns_per_cell_step": 1e9 * wall * P / (cells * nsteps),
            "grid_ns_per_cell_step": 1e9 * grid_s * P / (cells * nsteps),
        })

    if args.lagrange:
        lagrange_pair(args, picgas, os.path.join(build, "bin", "picgas-vnr"), env)
        if not rows:
            return 0
    if not rows:
        die("nothing was run")
    for r in rows:
        if r["kind"] != "strong":
            continue
        one = [q for q in rows if q["kind"] == "strong" and q["ranks"] == 1 and q["cells"] == r["cells"] and q["ppc"] == r["ppc"] and q["steps"] == r["steps"]]
        if one:
            r["speedup_vs_1_rank"] = r["particle_steps_per_s"] / one[0]["particle_steps_per_s"]
    weak = [r for r in rows if r["kind"] == "weak"]
    if len(weak) == 2:
        # weak scaling: the same particles per rank; efficiency = rate per rank on 2 over rate on 1
        weak[1]["speedup_vs_1_rank"] = weak[1]["particle_steps_per_s"] / weak[0]["particle_steps_per_s"]

    print()
    print(f"bytes per particle (stored) = {args.bytes_per_particle:g}, bytes per particle step = {args.bytes_per_step:g} "
          f"(triad: 24 B/element, write-allocate not counted); load balance: -pic_balance_interval {args.balance_interval} "
          f"-pic_balance_threshold {args.balance_threshold:g}")
    hdr = ["kind", "ranks", "cells", "ppc", "particles", "steps", "wall s", "p-steps/s", "ns/p-step", "ns/c-step",
           "grid ns/c", "triad GB/s", "bound p-st/s", "fraction", "bus frac", "speedup", "peak MB/rank", "migr %", "bal %",
           "ghost %", "wait %"]
    fmt = ("{:>6} {:>5} {:>5} {:>5} {:>9} {:>6} {:>8} {:>10} {:>9} {:>9} {:>9} {:>10} {:>12} {:>8} {:>8} {:>7} {:>12} {:>6} "
           "{:>6} {:>7} {:>6}")
    print(fmt.format(*hdr))
    for r in rows:
        sp = r["speedup_vs_1_rank"]
        print(fmt.format(r["kind"], r["ranks"], r["cells"], r["ppc"], r["particles"], r["steps"], f"{r['wall_s']:.3f}",
                         f"{r['particle_steps_per_s']:.3e}", f"{r['ns_per_particle_step']:.2f}", f"{r['ns_per_cell_step']:.1f}",
                         f"{r['grid_ns_per_cell_step']:.1f}", f"{r['triad_GBps']:.2f}",
                         f"{r['bound_particle_steps_per_s']:.3e}", f"{r['fraction_of_bound']:.3f}", f"{r['fraction_bus']:.3f}",
                         "-" if math.isnan(sp) else f"{sp:.2f}", f"{r['peak_rss_mb_per_rank']:.0f}",
                         f"{r['migrate_pct']:.1f}", f"{r['balance_pct']:.1f}", f"{r['ghost_pct']:.1f}", f"{r['wait_pct']:.1f}"))
    print()
    print("time per stage, percent of the time stepping (-log_view, average over ranks; ghost = VecScatterBegin+End, largest rank):")
    for label, cells, ppc, nsteps, P, pct, ghost in stage_tables:
        body = "  ".join(f"{s[4:]} {v:.1f}" for s, v in sorted(pct.items(), key=lambda kv: -kv[1]))
        print(f"  {label} {cells}x{ppc} {nsteps} steps, {P} rank{'s' if P > 1 else ''}: {body}; ghost {ghost:.1f}")
    print(f"bench: -log_view files in {logdir}", file=sys.stderr)

    if args.csv:
        d = os.path.dirname(os.path.abspath(args.csv))
        os.makedirs(d, exist_ok=True)
        with open(args.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
            w.writeheader()
            w.writerows(rows)
        print(f"bench: table written to {args.csv}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
