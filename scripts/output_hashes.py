#!/usr/bin/python3
"""Hashes of picgas outputs, for the "restructure without drift" test (tests/test_output_hashes.py).

A small set of configurations (CONFIGS: scenes, schemes, interpolations, density updates, grids,
boundaries, 1-3 ranks, two checkpoint/restart runs) is run, and of each run's HDF5 output (src/io.c,
PICWriteHDF5) and summary line the deterministic content is reduced to SHA-256 hashes:

- every numeric dataset (/grid/*, /particles/*, the scheme's own, e.g. /zones/*): the hash of its
  dtype (little-endian), its shape and its raw little-endian bytes in file order;
- every root attribute that does not depend on the clock, the machine or the command line
  (volatile_attr: wall_time, run_id, options, version, date, host, pid, ... are left out; time,
  steps, cells, mass_*, energy_*, l1_*, status, scene, scheme, ... are kept): numbers as above,
  strings as their UTF-8 bytes;
- every field of the "picgas: key=value ..." summary line that is deterministic (volatile_summary:
  wall, particle_steps_per_s, peak_rss_mb are left out; steps, time, mass_rel_change, retries,
  regrids, splits, sorts, l1_*, ... are kept): the hash of the printed value.

The comparison is over the keys of the reference: a dataset, attribute or summary field that only
the newer build writes is ignored; one of the reference that the newer build lacks is a difference.

  output_hashes.py generate --binary B [--out tests/data/output_hashes.json] [--only NAME ...]
  output_hashes.py check --binary B [--ref tests/data/output_hashes.json] [--only NAME ...]

generate runs every configuration with program B and writes the JSON; check runs them with B and
prints the differences from the JSON (exit status 1 if there are any). Use /usr/bin/python3
(h5py). Runs on more than one rank use mpirun --oversubscribe.
"""
import argparse
import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
DEFAULT_JSON = HERE.parent / "tests" / "data" / "output_hashes.json"
FORMAT = "picgas-output-hashes"
FORMAT_VERSION = 1
TIMEOUT = 120
MPI_ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"}

# ---------------------------------------------------------------------------------------------
# The configurations: name -> dict(args, ranks[, restart]). Each run takes about half a second
# (mostly start-up). restart = (K, M): the run is made with -pic_checkpoint_interval K
# -pic_ts_max_steps M (the last checkpoint at the largest multiple of K below M), then finished
# with -pic_restart; the restarted run's output is hashed. "restart_of" names the uninterrupted
# configuration the restarted one must equal (but for RESTART_CHANGES).
# ---------------------------------------------------------------------------------------------

BLAST = ["-pic_scene", "blastwave", "-pic_da_grid_x", 60, "-pic_ppc", 10]
SOD = ["-pic_scene", "sod", "-pic_da_grid_x", 40, "-pic_ppc", 10]
ADAPTIVE = ["-pic_grid", "adaptive", "-pic_grid_interval", 7, "-pic_ppc_min", 6, "-pic_ppc_max", 24]

# The individual scheme's rules named explicitly: the paper's (exp, mass, mass: the default before
# issue 15, whose hashes these configurations keep) and the old volume update with the paper's
# pressure and energy rules; VOLEX the volume exchange (the default from issue 15 until the relax
# exchange); the configurations without them run today's defaults (jacobian, volume, relax)
PAPER = ["-pic_density_update", "exp", "-pic_pressure_average", "mass", "-pic_energy_exchange", "mass"]
VOLUME = ["-pic_density_update", "volume", "-pic_pressure_average", "mass", "-pic_energy_exchange", "mass"]
VOLEX = ["-pic_energy_exchange", "volume"]

CONFIGS = {
    "blast-individual-linear": dict(args=BLAST + PAPER),
    "blast-classic-quadratic": dict(args=BLAST + ["-pic_scheme", "classic", "-pic_interp", "quadratic"]),
    "blast-individual-volume": dict(args=BLAST + VOLUME),
    "blast-lagrange": dict(args=["-pic_scene", "blastwave", "-pic_scheme", "lagrange", "-pic_da_grid_x", 60]),
    "sod-individual-quadratic": dict(args=SOD + PAPER + ["-pic_interp", "quadratic"]),
    "sod-classic-linear": dict(args=SOD + ["-pic_scheme", "classic"]),
    "sod-individual-volume-quadratic": dict(args=SOD + VOLUME + ["-pic_interp", "quadratic"]),
    "sod-lagrange": dict(args=["-pic_scene", "sod", "-pic_scheme", "lagrange", "-pic_da_grid_x", 50]),
    "sod-stretched": dict(args=SOD + PAPER + ["-pic_grid", "stretched", "-pic_grid_stretch", 1.02]),
    "blast-stretched-classic": dict(args=BLAST + ["-pic_scheme", "classic", "-pic_grid", "stretched",
                                                  "-pic_grid_stretch", 1.02]),
    "blast-adaptive": dict(args=BLAST + PAPER + ADAPTIVE),
    "sod-adaptive-classic-quadratic": dict(args=SOD + ["-pic_grid", "adaptive", "-pic_scheme", "classic",
                                                       "-pic_interp", "quadratic"]),
    "blast-individual-linear-2ranks": dict(args=BLAST + PAPER, ranks=2),
    "blast-adaptive-2ranks": dict(args=BLAST + PAPER + ADAPTIVE, ranks=2),
    "sod-classic-quadratic-3ranks": dict(args=SOD + ["-pic_scheme", "classic", "-pic_interp", "quadratic"], ranks=3),
    "sod-lagrange-3ranks": dict(args=["-pic_scene", "sod", "-pic_scheme", "lagrange", "-pic_da_grid_x", 50], ranks=3),
    "sod-periodic-2ranks": dict(args=SOD + PAPER + ["-pic_bc_left", "periodic", "-pic_bc_right", "periodic",
                                                    "-pic_ts_max_time", 0.3], ranks=2),
    "sod-outflow": dict(args=SOD + PAPER + ["-pic_bc_left", "outflow", "-pic_bc_right", "outflow", "-pic_ts_max_time", 0.3]),
    "sod-inflow-outflow": dict(args=SOD + PAPER + ["-pic_bc_left", "inflow", "-pic_inflow_left", "1,0.5,1",
                                                   "-pic_bc_right", "outflow", "-pic_ts_max_time", 0.15]),
    "restart-blast-individual-linear": dict(args=BLAST + PAPER, restart=(20, 45), restart_of="blast-individual-linear"),
    "restart-blast-adaptive-2ranks": dict(args=BLAST + PAPER + ADAPTIVE, ranks=2, restart=(20, 45),
                                          restart_of="blast-adaptive-2ranks"),
    # the individual scheme of issue 15's first defaults (jacobian, volume average, volume exchange),
    # the exchange named since the default became relax
    "blast-consistent-linear": dict(args=BLAST + VOLEX),
    "blast-consistent-quadratic-2ranks": dict(args=BLAST + ["-pic_interp", "quadratic"] + VOLEX, ranks=2),
    "sod-consistent-stretched-quadratic": dict(args=SOD + ["-pic_interp", "quadratic", "-pic_grid", "stretched",
                                                           "-pic_grid_stretch", 1.02] + VOLEX),
    "sod-consistent-inflow-outflow": dict(args=SOD + ["-pic_bc_left", "inflow", "-pic_inflow_left", "1,0.5,1",
                                                      "-pic_bc_right", "outflow", "-pic_ts_max_time", 0.15] + VOLEX),
    "blast-consistent-adaptive": dict(args=BLAST + ADAPTIVE + VOLEX),
    "restart-blast-consistent-quadratic-2ranks": dict(args=BLAST + ["-pic_interp", "quadratic"] + VOLEX, ranks=2,
                                                      restart=(20, 45), restart_of="blast-consistent-quadratic-2ranks"),
    # today's default individual scheme (jacobian, volume average, relax exchange)
    "blast-relax-linear": dict(args=BLAST),
    "blast-relax-quadratic-2ranks": dict(args=BLAST + ["-pic_interp", "quadratic"], ranks=2),
    "sod-relax-stretched-quadratic": dict(args=SOD + ["-pic_interp", "quadratic", "-pic_grid", "stretched",
                                                      "-pic_grid_stretch", 1.02]),
    "sod-relax-inflow-outflow": dict(args=SOD + ["-pic_bc_left", "inflow", "-pic_inflow_left", "1,0.5,1",
                                                 "-pic_bc_right", "outflow", "-pic_ts_max_time", 0.15]),
    "blast-relax-adaptive": dict(args=BLAST + ADAPTIVE),
    "restart-blast-relax-quadratic-2ranks": dict(args=BLAST + ["-pic_interp", "quadratic"], ranks=2, restart=(20, 45),
                                                 restart_of="blast-relax-quadratic-2ranks"),
}

# What a restart legitimately changes against the uninterrupted run (found by trying: generate
# writes what differs into the JSON's "restart_changes" and refuses anything else): the summary's
# restart_step (only a restarted run has it) and the counts of work done since the process
# started (sorts, repartitions: the restarted process counts only its own). Every dataset and
# every deterministic attribute of the HDF5 output is the same.
RESTART_CHANGES = {"summary": {"restart_step", "repartitions", "sorts"}, "datasets": set(), "attrs": set()}
# of those, the per-process work counters are not compared for a restarted run either (a change
# that makes them carry over a restart is not a change of the results)
RESTART_UNCOMPARED = {"summary": {"repartitions", "sorts"}}

# ---------------------------------------------------------------------------------------------
# What is deterministic
# ---------------------------------------------------------------------------------------------

# name parts ("_"-separated) of attributes and summary fields that depend on the clock, the
# machine, the process or the command line; "time" (the simulated time) is not one of them
VOLATILE_PARTS = {"wall", "clock", "elapsed", "date", "datetime", "timestamp", "started", "finished", "created",
                  "host", "hostname", "machine", "node", "user", "cwd", "pid", "uuid", "run", "version",
                  "options", "option", "cmdline", "command", "argv", "rss", "mb", "s"}
VOLATILE_NAMES = {"wall_time", "run_id", "options", "options_checksum", "version", "picgas_version",
                  "petsc_version", "hdf5_version", "date", "host", "hostname", "pid", "particle_steps_per_s",
                  "peak_rss_mb", "wall"}


def _volatile(name):
    n = name.lower()
    return n in VOLATILE_NAMES or bool(set(re.split(r"[^a-z0-9]+", n)) & VOLATILE_PARTS)


def volatile_attr(name):
    """True for a root attribute whose value depends on the clock, machine, process or options."""
    return _volatile(name)


def volatile_summary(key):
    """True for a summary field that depends on the clock or the machine (wall, particle_steps_per_s
    (the "s" part), peak_rss_mb)."""
    return _volatile(key)


# ---------------------------------------------------------------------------------------------
# Hashing
# ---------------------------------------------------------------------------------------------

def hash_array(a):
    """SHA-256 of a numeric array: its little-endian dtype, its shape and its raw bytes (C order)."""
    a = np.asarray(a)
    a = np.ascontiguousarray(a, dtype=a.dtype.newbyteorder("<"))
    h = hashlib.sha256()
    h.update(("%s|%s|" % (a.dtype.str, ",".join(str(n) for n in a.shape))).encode())
    h.update(a.tobytes())
    return h.hexdigest()


def hash_bytes(b):
    return hashlib.sha256(b).hexdigest()


def _attr_value(v):
    """(hash, JSON-able value) of an attribute value."""
    if isinstance(v, (bytes, np.bytes_)):
        s = bytes(v).decode("utf-8", "replace")
        return hash_bytes(b"str|" + bytes(v)), s
    if isinstance(v, str):
        return hash_bytes(b"str|" + v.encode()), v
    a = np.asarray(v)
    if a.dtype.kind in "SUO":
        items = [x.decode() if isinstance(x, bytes) else str(x) for x in a.ravel()]
        return hash_bytes(("strs|" + "\0".join(items)).encode()), items
    val = a.item() if a.size == 1 else a.tolist()
    return hash_array(a), val


def hash_h5(path):
    """{"datasets": {"/grid/rho": {"sha256", "shape", "dtype"}}, "attrs": {name: {"sha256", "value"}}} of
    a picgas HDF5 output: every numeric dataset, every deterministic root attribute."""
    import h5py
    datasets, attrs = {}, {}
    with h5py.File(str(path), "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and obj.dtype.kind in "biuf":
                a = obj[...]
                datasets["/" + name] = {"sha256": hash_array(a), "shape": list(a.shape), "dtype": a.dtype.str}
        f.visititems(visit)
        for k in sorted(f.attrs):
            if volatile_attr(k):
                continue
            h, val = _attr_value(f.attrs[k])
            attrs[k] = {"sha256": h, "value": val}
    return {"datasets": dict(sorted(datasets.items())), "attrs": attrs}


def parse_summary(stdout):
    """The key=value tokens (as printed) of the one "picgas:" line of stdout that has them."""
    lines = [ln for ln in stdout.splitlines() if ln.startswith("picgas:") and "=" in ln]
    if len(lines) != 1:
        raise RuntimeError("expected one 'picgas:' summary line, got %d:\n%s" % (len(lines), stdout))
    out = {}
    for tok in lines[0].split()[1:]:
        k, sep, v = tok.partition("=")
        if not sep:
            raise RuntimeError("token %r of the summary line is not key=value" % tok)
        out[k] = v
    return out


def hash_summary(stdout):
    """{key: {"sha256", "value"}} of the deterministic fields of the summary line."""
    return {k: {"sha256": hash_bytes(("summary|%s=%s" % (k, v)).encode()), "value": v}
            for k, v in sorted(parse_summary(stdout).items()) if not volatile_summary(k)}


# ---------------------------------------------------------------------------------------------
# Running
# ---------------------------------------------------------------------------------------------

def command(binary, args, ranks):
    args = [str(a) for a in args]
    if ranks == 1:
        return [str(binary)] + args
    return [shutil.which("mpirun") or "mpirun", "--oversubscribe", "-n", str(ranks), str(binary)] + args


def _run(binary, args, ranks, cwd):
    env = dict(os.environ)
    env.update(MPI_ENV)
    cmd = command(binary, args, ranks)
    p = subprocess.run(cmd, cwd=str(cwd), env=env, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE, text=True, timeout=TIMEOUT)
    if p.returncode != 0:
        raise RuntimeError("picgas failed (%d): %s\nstdout:\n%s\nstderr:\n%s" % (p.returncode, " ".join(cmd), p.stdout,
                                                                                 p.stderr))
    return p.stdout


def run_config(binary, config, workdir, runner=None):
    """Runs one configuration in workdir; returns {"datasets", "attrs", "summary"} of its output.

    runner(args, ranks, cwd) -> stdout runs the program (default: binary, directly or under mpirun;
    the test passes conftest's run, with its timeouts and its valgrind and sanitizer modes)."""
    workdir = Path(workdir)
    if runner is None:
        def runner(args, ranks, cwd):
            return _run(binary, args, ranks, cwd)
    ranks = config.get("ranks", 1)
    out = workdir / "out.h5"
    if "restart" in config:
        k, m = config["restart"]
        ck = workdir / "ck.h5"
        runner(list(config["args"]) + ["-pic_checkpoint_interval", k, "-pic_checkpoint_file", ck,
                                       "-pic_ts_max_steps", m, "-pic_output", workdir / "part.h5"], ranks, workdir)
        if not ck.exists():
            raise RuntimeError("no checkpoint %s after %d steps with -pic_checkpoint_interval %d" % (ck, m, k))
        stdout = runner(["-pic_restart", ck, "-pic_ts_max_steps", 100000, "-pic_output", out], ranks, workdir)
    else:
        stdout = runner(list(config["args"]) + ["-pic_output", out], ranks, workdir)
    if not out.exists():
        raise RuntimeError("no output file %s" % out)
    h = hash_h5(out)
    h["summary"] = hash_summary(stdout)
    return h


def config_record(config):
    """The JSON form of a configuration (what the reference was made with)."""
    rec = {"args": [str(a) for a in config["args"]], "ranks": config.get("ranks", 1)}
    if "restart" in config:
        rec["restart"] = list(config["restart"])
        rec["restart_of"] = config["restart_of"]
    return rec


# ---------------------------------------------------------------------------------------------
# Comparing
# ---------------------------------------------------------------------------------------------

SECTIONS = (("datasets", "dataset"), ("attrs", "attribute"), ("summary", "summary field"))


def compare(ref, new, skip=None):
    """Differences of new from ref over the keys of ref, as readable lines: a key of ref missing
    from new, or a different hash. skip: {section: set of keys} not compared (by default, for a
    restarted configuration (ref has "restart_of"), RESTART_UNCOMPARED)."""
    diffs = []
    if skip is None:
        skip = RESTART_UNCOMPARED if "restart_of" in ref else {}
    for sec, what in SECTIONS:
        for k, r in ref.get(sec, {}).items():
            if k in skip.get(sec, ()):
                continue
            n = new.get(sec, {}).get(k)
            if n is None:
                diffs.append("%s %s: missing (reference %s)" % (what, k, _show(r)))
            elif n["sha256"] != r["sha256"]:
                diffs.append("%s %s: %s, reference %s" % (what, k, _show(n), _show(r)))
    return diffs


def _show(entry):
    if "value" in entry:
        return "%r" % (entry["value"],)
    return "shape %s dtype %s sha256 %s" % (entry.get("shape"), entry.get("dtype"), entry["sha256"][:16])


def restart_changes(restarted, full):
    """{section: sorted keys} where the restarted run differs from the uninterrupted one (either side
    having a key the other lacks, or a different hash)."""
    out = {}
    for sec, _ in SECTIONS:
        a, b = restarted.get(sec, {}), full.get(sec, {})
        keys = sorted(k for k in set(a) | set(b) if k not in a or k not in b or a[k]["sha256"] != b[k]["sha256"])
        if keys:
            out[sec] = keys
    return out


def load_reference(path=DEFAULT_JSON):
    with open(str(path)) as f:
        ref = json.load(f)
    if ref.get("format") != FORMAT or ref.get("format_version") != FORMAT_VERSION:
        raise RuntimeError("%s is not a %s file of version %d" % (path, FORMAT, FORMAT_VERSION))
    return ref


# ---------------------------------------------------------------------------------------------
# CLI
# ---------------------------------------------------------------------------------------------

def _selected(only):
    names = list(CONFIGS)
    if only:
        unknown = [n for n in only if n not in CONFIGS]
        if unknown:
            raise SystemExit("unknown configuration(s) %s; known: %s" % (", ".join(unknown), ", ".join(names)))
        names = [n for n in names if n in only]
    return names


def generate(binary, out, only=None):
    results = {}
    with tempfile.TemporaryDirectory(prefix="picgas-hashes-") as tmp:
        for name in _selected(only):
            d = Path(tmp) / name
            d.mkdir()
            results[name] = run_config(binary, CONFIGS[name], d)
            print("%-36s %2d datasets %2d attributes %2d summary fields" % (
                name, len(results[name]["datasets"]), len(results[name]["attrs"]), len(results[name]["summary"])))
    old = {}
    if only and Path(out).exists():
        old = load_reference(out)["configs"]
    configs = dict(old)
    for name, h in results.items():
        configs[name] = dict(config_record(CONFIGS[name]), **h)
    configs = {n: configs[n] for n in CONFIGS if n in configs}
    # a restarted run must equal the uninterrupted one but for what a restart legitimately changes
    bad = []
    for name, c in configs.items():
        if "restart_of" not in c:
            continue
        full = configs.get(c["restart_of"])
        if full is None:
            bad.append("%s: its uninterrupted configuration %s is not in the file" % (name, c["restart_of"]))
            continue
        ch = restart_changes(c, full)
        c["restart_changes"] = ch
        extra = {sec: sorted(set(keys) - RESTART_CHANGES[sec]) for sec, keys in ch.items()}
        extra = {sec: keys for sec, keys in extra.items() if keys}
        if extra:
            bad.append("%s differs from %s in %s" % (name, c["restart_of"], extra))
    if bad:
        raise SystemExit("not written:\n" + "\n".join(bad))
    doc = {"format": FORMAT, "format_version": FORMAT_VERSION,
           "comment": "SHA-256 of picgas outputs; written by scripts/output_hashes.py generate, checked by "
                      "tests/test_output_hashes.py. Regenerate only in a commit that changes the numerics on purpose.",
           "configs": configs}
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    tmp = str(out) + ".tmp"
    with open(tmp, "w") as f:
        f.write(dumps(doc))
    os.replace(tmp, str(out))
    print("wrote %s (%d configurations)" % (out, len(configs)))


def dumps(doc):
    """JSON text of the reference with one line per dataset, attribute or summary field (so that a
    regenerated file's diff names what changed)."""
    lines = ["{"]
    head = [(k, v) for k, v in doc.items() if k != "configs"]
    for k, v in head:
        lines.append(" %s: %s," % (json.dumps(k), json.dumps(v)))
    lines.append(' "configs": {')
    names = list(doc["configs"])
    for i, name in enumerate(names):
        c = doc["configs"][name]
        lines.append("  %s: {" % json.dumps(name))
        keys = list(c)
        for j, k in enumerate(keys):
            end = "," if j < len(keys) - 1 else ""
            v = c[k]
            if k in ("datasets", "attrs", "summary"):
                lines.append("   %s: {" % json.dumps(k))
                items = list(v.items())
                for m, (kk, vv) in enumerate(items):
                    lines.append("    %s: %s%s" % (json.dumps(kk), json.dumps(vv, sort_keys=True),
                                                   "," if m < len(items) - 1 else ""))
                lines.append("   }" + end)
            else:
                lines.append("   %s: %s%s" % (json.dumps(k), json.dumps(v, sort_keys=True), end))
        lines.append("  }" + ("," if i < len(names) - 1 else ""))
    lines.append(" }")
    lines.append("}")
    text = "\n".join(lines) + "\n"
    assert json.loads(text) == json.loads(json.dumps(doc))
    return text


def check(binary, refpath, only=None):
    ref = load_reference(refpath)["configs"]
    ndiff = 0
    with tempfile.TemporaryDirectory(prefix="picgas-hashes-") as tmp:
        for name in _selected(only):
            if name not in ref:
                print("%s: not in %s (regenerate)" % (name, refpath))
                ndiff += 1
                continue
            if {k: v for k, v in ref[name].items() if k in ("args", "ranks", "restart", "restart_of")} != \
                    config_record(CONFIGS[name]):
                print("%s: options differ from the reference's (regenerate)" % name)
                ndiff += 1
                continue
            d = Path(tmp) / name
            d.mkdir()
            diffs = compare(ref[name], run_config(binary, CONFIGS[name], d))
            print("%-36s %s" % (name, "same" if not diffs else "%d differences" % len(diffs)))
            for line in diffs:
                print("    " + line)
            ndiff += len(diffs)
    return 1 if ndiff else 0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    g = sub.add_parser("generate", help="run every configuration and write the reference JSON")
    g.add_argument("--binary", required=True, help="the picgas program (e.g. a pristine build's bin/picgas)")
    g.add_argument("--out", default=str(DEFAULT_JSON))
    g.add_argument("--only", nargs="*", help="only these configurations (the others kept from --out)")
    c = sub.add_parser("check", help="run every configuration and print the differences from the JSON")
    c.add_argument("--binary", required=True)
    c.add_argument("--ref", default=str(DEFAULT_JSON))
    c.add_argument("--only", nargs="*")
    a = ap.parse_args(argv)
    if not Path(a.binary).exists():
        raise SystemExit("no program at %s" % a.binary)
    if a.cmd == "generate":
        generate(a.binary, a.out, a.only)
        return 0
    return check(a.binary, a.ref, a.only)


if __name__ == "__main__":
    sys.exit(main())
