#!/usr/bin/python3
"""picgas benchmark: particle throughput against the memory-bandwidth bound, in one run.

For each rank count (default 1 and 2) this runs

    mpirun -n P build/bin/picgas -pic_scene blastwave -pic_da_grid_x CELLS -pic_ppc PPC
           -pic_scheme individual -pic_interp linear [-pic_ts_max_steps STEPS]

reads the summary line ("picgas: key=value ..."), and right after it measures the memory
bandwidth with build/bin/picgas-triad on arrays as large as one rank's particle data
(particles / P x --bytes-per-particle). For P ranks it runs P triads at once, one per core
(mpirun -n P, all started at the same instant and timed in the same window) and sums them.
The bound on the throughput is that bandwidth divided by --bytes-per-step (the bytes a
particle step moves), and the table shows which fraction of it picgas reached.

The triad counts 24 bytes per element (no write-allocate), as STREAM does; --bytes-per-step
should be counted the same way.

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
import shlex
import subprocess
import sys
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


def run_picgas(args, picgas, nranks, env):
    cmd = mpirun(nranks) + [
        picgas,
        "-pic_scene", "blastwave",
        "-pic_scheme", args.scheme,
        "-pic_interp", args.interp,
        "-pic_da_grid_x", str(args.cells),
        "-pic_ppc", str(args.ppc),
    ]
    if args.steps is not None:
        cmd += ["-pic_ts_max_steps", str(args.steps)]
    cmd += args.picgas_options
    p, elapsed = run(cmd, env, "picgas")
    lines = [ln for ln in p.stdout.splitlines() if ln.startswith("picgas:")]
    if len(lines) != 1:
        sys.stderr.write(p.stdout)
        sys.stderr.write(p.stderr)
        die(f"picgas printed {len(lines)} summary lines, expected exactly one")
    kv = parse_kv(lines[0], "picgas:")
    for k in ("cells", "ppc", "ranks", "steps", "wall"):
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


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 epilog="Extra picgas options may follow '--'.")
    ap.add_argument("--build", default="build", help="build directory with bin/picgas and bin/picgas-triad (default: build)")
    ap.add_argument("--cells", type=int, default=400, help="cells, -pic_da_grid_x (default 400)")
    ap.add_argument("--ppc", type=int, default=1000, help="particles per cell, -pic_ppc (default 1000)")
    ap.add_argument("--steps", type=int, default=None, help="stop after this many steps (-pic_ts_max_steps); default: run to t=0.038")
    ap.add_argument("--ranks", default="1,2", help="comma-separated rank counts (default 1,2)")
    ap.add_argument("--scheme", default="individual", choices=["individual", "classic"])
    ap.add_argument("--interp", default="linear", choices=["linear", "quadratic"])
    # Defaults from the data layout (src/particles.c): the step touches x, m, u, e and, for the
    # individual scheme, rho (8 B each); DMSwarm adds its id (8 B) and rank (4 B) fields.
    # Per particle step the fused pass reads x m e [rho] and writes x u e [rho]: counted as the
    # triad counts (no write-allocate), individual 32 + 32 = 64 B, classic 24 + 24 = 48 B.
    ap.add_argument("--bytes-per-particle", type=float, default=None,
                    help="bytes of stored particle data per particle; sizes the triad arrays "
                         "(default 52 individual, 44 classic)")
    ap.add_argument("--bytes-per-step", type=float, default=None,
                    help="bytes moved per particle step, counted as the triad counts "
                         "(default 64 individual, 48 classic)")
    ap.add_argument("--triad-seconds", type=float, default=1.0, help="length of each triad timing window (default 1)")
    ap.add_argument("--repeat", type=int, default=1, help="picgas runs per rank count; the fastest is kept (default 1)")
    ap.add_argument("--csv", default=None, metavar="FILE", help="also write the table as CSV")
    ap.add_argument("picgas_options", nargs="*", help=argparse.SUPPRESS)
    args = ap.parse_args()

    if args.cells < 2 or args.ppc < 1 or (args.steps is not None and args.steps < 1) or args.repeat < 1:
        die("--cells must be >= 2, --ppc, --steps and --repeat >= 1", 2)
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

    rows = []
    for P in ranks:
        if P > ncores:
            print(f"bench: skipping ranks={P}: only {ncores} cores here and timings are never oversubscribed", file=sys.stderr)
            continue
        if P > args.cells:
            print(f"bench: skipping ranks={P}: more ranks than cells", file=sys.stderr)
            continue
        best = None
        for _ in range(args.repeat):
            kv, line, _elapsed = run_picgas(args, picgas, P, env)
            print(line, flush=True)
            if best is None or float(kv["wall"]) < float(best["wall"]):
                best = kv
        kv = best
        cells, ppc, steps, wall = int(kv["cells"]), int(kv["ppc"]), int(kv["steps"]), float(kv["wall"])
        if int(kv["ranks"]) != P:
            die(f"picgas reports ranks={kv['ranks']}, expected {P}")
        particles = cells * ppc
        if "particle_steps_per_s" in kv:
            rate = float(kv["particle_steps_per_s"])
        else:
            rate = particles * steps / wall if wall > 0 else float("nan")
        bytes_per_rank = math.ceil(particles / P) * args.bytes_per_particle
        gbs, parts = run_triad(triad, P, bytes_per_rank, args.triad_seconds, env)
        bound = gbs * 1e9 / args.bytes_per_step
        rows.append({
            "ranks": P, "cells": cells, "ppc": ppc, "particles": particles, "steps": steps,
            "wall_s": wall, "particle_steps_per_s": rate, "triad_bytes_per_rank": int(bytes_per_rank),
            "triad_GBps": gbs, "triad_GBps_per_rank": " ".join(f"{g:.2f}" for g in parts),
            "bound_particle_steps_per_s": bound, "fraction_of_bound": rate / bound,
        })

    if not rows:
        die("nothing was run")

    print()
    sizes = ", ".join(f"{r['triad_bytes_per_rank'] / 1e6:.1f} MB x {r['ranks']}" for r in rows)
    print(f"bytes per particle (stored) = {args.bytes_per_particle:g}, bytes per particle step = {args.bytes_per_step:g}; "
          f"triad arrays per rank: {sizes} (24 B/element, write-allocate not counted)")
    hdr = ["ranks", "cells", "ppc", "particles", "steps", "wall s", "particle-steps/s", "triad GB/s", "bound p-steps/s", "fraction"]
    fmt = "{:>5} {:>6} {:>6} {:>10} {:>7} {:>9} {:>16} {:>10} {:>16} {:>8}"
    print(fmt.format(*hdr))
    for r in rows:
        print(fmt.format(r["ranks"], r["cells"], r["ppc"], r["particles"], r["steps"], f"{r['wall_s']:.3f}",
                         f"{r['particle_steps_per_s']:.3e}", f"{r['triad_GBps']:.2f}",
                         f"{r['bound_particle_steps_per_s']:.3e}", f"{r['fraction_of_bound']:.3f}"))

    if args.csv:
        with open(args.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
            w.writeheader()
            w.writerows(rows)
        print(f"bench: table written to {args.csv}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
