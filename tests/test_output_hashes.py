"""Restructure without drift: the program's outputs stay bit for bit what they were.

Each configuration of scripts/output_hashes.py (CONFIGS: blast wave and Sod; the classic,
individual and Lagrangian schemes; linear and quadratic interpolation; -pic_density_update volume;
uniform, stretched and adaptive grids with splitting and merging; 1, 2 and 3 ranks; periodic,
outflow and inflow ends; two checkpoint/restart runs) is run with the build under test and its
output compared with the SHA-256 hashes stored in tests/data/output_hashes.json:

- every numeric dataset of the HDF5 output (/grid/*, /particles/*, /zones/*): dtype, shape and the
  raw little-endian bytes in file order;
- every root attribute that does not depend on the clock, the machine or the command line (time,
  steps, cells, ppc, ranks, mass_*, energy_*, l1_*, status, scene, scheme, bc_*, ...; not
  wall_time, run_id, options, version, date, host, pid, ...);
- the deterministic fields of the summary line (steps, time, mass_rel_change, energy_rel_change,
  retries, regrids, splits, merges, sorts, imbalance, l1_*, ...; not wall, particle_steps_per_s,
  peak_rss_mb).

Only the keys stored in the reference are compared: datasets, attributes and summary fields that a
newer build adds are ignored; a stored one that is missing or different fails the test, which names
it (with the new and the stored value for attributes and summary fields). A restarted run is stored
separately and must equal its uninterrupted configuration but for what a restart legitimately
changes (RESTART_CHANGES: the summary's restart_step and the per-process counts sorts and
repartitions; no dataset, no attribute).

The reference was generated with the build of the code before the reliability round (issue 13).
Issue 15 changed the individual scheme's defaults (jacobian density update, volume-average
pressure, volume energy exchange): the configurations made before it name the paper's rules (or the
volume update with the paper's pressure and energy rules) explicitly and keep their hashes bit for
bit (the JSON gained only the new attributes and summary fields), and the "consistent"
configurations, today's defaults, were generated with the build of issue 15:

    /usr/bin/python3 scripts/output_hashes.py generate --binary PRISTINE/build/bin/picgas
    /usr/bin/python3 scripts/output_hashes.py check --binary build/bin/picgas     # differences only

A change that alters the numerics ON PURPOSE regenerates the JSON (generate --binary of the new
build) in the SAME commit and says in the commit message why the results change; a change that is
meant to keep the results (a restructuring, a new option, a new attribute) must pass unchanged.
A new configuration is one entry of CONFIGS, then generate (with --only NAME it keeps the others).

Under valgrind or the sanitizers (PICGAS_VALGRIND / PICGAS_SANITIZER) one configuration of each
kind (a plain run, a restart) is run.
"""
import math
import os
import sys

import h5py
import numpy as np
import pytest

from conftest import BINARY, SANITIZER, SOURCE_DIR, run, slow_except

sys.path.insert(0, str(SOURCE_DIR / "scripts"))
import output_hashes as oh  # noqa: E402

REFERENCE = SOURCE_DIR / "tests" / "data" / "output_hashes.json"
CHECKER = bool(os.environ.get("PICGAS_VALGRIND")) or SANITIZER
CHECKER_CASES = {"blast-individual-linear", "restart-blast-individual-linear"}


@pytest.fixture(scope="module")
def reference():
    assert REFERENCE.exists(), "no reference %s: run scripts/output_hashes.py generate" % REFERENCE
    return oh.load_reference(REFERENCE)["configs"]


def runner(args, ranks, cwd):
    return run(args, ranks=ranks, cwd=cwd).stdout


@pytest.mark.parametrize("name", slow_except(list(oh.CONFIGS), "sod-classic-linear"))
def test_output_unchanged(tmp_path, reference, name):
    """The run's datasets, deterministic attributes and summary fields hash as stored."""
    if CHECKER and name not in CHECKER_CASES:
        pytest.skip("one configuration of each kind under valgrind or the sanitizers")
    assert name in reference, "configuration %s is not in %s: regenerate it (generate --only %s)" % (
        name, REFERENCE, name)
    ref = reference[name]
    stored = {k: ref[k] for k in ("args", "ranks", "restart", "restart_of") if k in ref}
    assert stored == oh.config_record(oh.CONFIGS[name]), \
        "the options of %s in scripts/output_hashes.py are not the reference's: regenerate it" % name
    new = oh.run_config(BINARY, oh.CONFIGS[name], tmp_path, runner=runner)
    diffs = oh.compare(ref, new)
    assert not diffs, "%s (%s on %d rank(s)) differs from the reference:\n  %s" % (
        name, " ".join(ref["args"]), ref["ranks"], "\n  ".join(diffs))


def test_reference_covers_the_configurations(reference):
    """Every configuration has its reference and the reference holds no other (a renamed or removed
    configuration regenerates the file); each entry hashes datasets, attributes and summary fields."""
    assert list(reference) == list(oh.CONFIGS)
    for name, c in reference.items():
        assert c["datasets"] and c["attrs"] and c["summary"], name
        assert {"/grid/rho", "/grid/faces"} <= set(c["datasets"]), name
        assert {"time", "steps", "mass_final", "energy_final", "status"} <= set(c["attrs"]), name
        assert {"steps", "time", "mass_rel_change", "energy_rel_change", "retries"} <= set(c["summary"]), name
        for sec in ("attrs", "summary"):
            assert not [k for k in c[sec] if oh._volatile(k)], (name, sec)


def test_restart_references_equal_the_uninterrupted_runs(reference):
    """The stored restarted runs differ from their uninterrupted configurations only in what a
    restart legitimately changes (and the file's restart_changes say what that was)."""
    restarts = [n for n, c in reference.items() if "restart_of" in c]
    assert len(restarts) >= 1
    for name in restarts:
        c = reference[name]
        full = reference[c["restart_of"]]
        ch = oh.restart_changes(c, full)
        assert ch == c["restart_changes"], name
        assert "datasets" not in ch and "attrs" not in ch, (name, ch)
        assert set(ch.get("summary", ())) <= oh.RESTART_CHANGES["summary"], (name, ch)
        assert c["summary"]["steps"] == full["summary"]["steps"] and c["summary"]["restart_step"], name


# --- the filters and the hashes themselves (no program run) ----------------------------------

# name: (volatile as an attribute of the output / a field of the summary line)
NAMES = {
    "wall_time": True, "run_id": True, "options": True, "options_checksum": True, "version": True,
    "picgas_version": True, "date": True, "host": True, "hostname": True, "pid": True, "start_date": True,
    "wall": True, "particle_steps_per_s": True, "peak_rss_mb": True,
    "time": False, "steps": False, "cells": False, "ppc": False, "ranks": False, "mass_initial": False,
    "mass_final": False, "mass_in": False, "energy_final": False, "energy_rel_change": False, "l1_rho": False,
    "status": False, "scene": False, "scheme": False, "interp": False, "grid": False, "regrids": False,
    "splits": False, "merges": False, "retries": False, "sorts": False, "imbalance": False, "restart_step": False,
    "bc_left": False, "reference": False, "gamma": False, "pinf": False,
}


@pytest.mark.parametrize("name", list(NAMES))
def test_volatile_names(name):
    assert oh.volatile_attr(name) == NAMES[name]
    assert oh.volatile_summary(name) == NAMES[name]


def _write(path, rho, attrs, extra=None):
    with h5py.File(str(path), "w") as f:
        f.create_dataset("grid/rho", data=rho)
        f.create_dataset("grid/faces", data=np.linspace(0, 1, rho.size + 1))
        for k, v in (extra or {}).items():
            f.create_dataset(k, data=v)
        for k, v in attrs.items():
            f.attrs[k] = v


def _one_ulp_up(a, i):
    a = a.copy()
    a[i] = np.nextafter(a[i], np.inf)
    return a


# change: (what is done to the file written by _write, what compare must name; None: nothing)
EDITS = {
    "one-ulp-in-a-dataset": (lambda rho, a: (_one_ulp_up(rho, 3), a), "dataset /grid/rho"),
    "same-values-other-shape": (lambda rho, a: (rho.reshape(2, -1), a), "dataset /grid/rho"),
    "an-attribute-changes": (lambda rho, a: (rho, dict(a, steps=np.int32(8))), "attribute steps"),
    "a-string-attribute-changes": (lambda rho, a: (rho, dict(a, status=b"failed")), "attribute status"),
    "an-attribute-goes": (lambda rho, a: (rho, {k: v for k, v in a.items() if k != "mass_final"}),
                          "attribute mass_final: missing"),
    "wall-time-changes": (lambda rho, a: (rho, dict(a, wall_time=9.5)), None),
    "new-attributes": (lambda rho, a: (rho, dict(a, run_id=b"x", picgas_version=b"2", restarts=np.int32(1))), None),
    "a-new-dataset": (lambda rho, a: (rho, a, {"particles/id": np.arange(4)}), None),
}


@pytest.mark.parametrize("edit", list(EDITS))
def test_compare_names_what_changed(tmp_path, edit):
    rho = np.linspace(0.1, 1.0, 10)
    attrs = {"time": 0.2, "steps": np.int32(7), "mass_final": 0.5625, "status": b"complete", "wall_time": 0.01}
    _write(tmp_path / "a.h5", rho, attrs)
    ref = oh.hash_h5(tmp_path / "a.h5")
    assert "wall_time" not in ref["attrs"] and set(ref["datasets"]) == {"/grid/rho", "/grid/faces"}
    f, what = EDITS[edit]
    _write(tmp_path / "b.h5", *f(rho, attrs))
    diffs = oh.compare(ref, oh.hash_h5(tmp_path / "b.h5"))
    if what is None:
        assert diffs == []
    else:
        assert len(diffs) == 1 and diffs[0].startswith(what), diffs


def test_hash_is_of_the_little_endian_bytes():
    a = np.array([1.0, -0.0, math.pi])
    assert oh.hash_array(a) == oh.hash_array(a.astype(">f8"))
    assert oh.hash_array(a) != oh.hash_array(np.array([1.0, 0.0, math.pi]))  # -0.0 is not 0.0
    assert oh.hash_array(np.arange(3, dtype=np.int32)) != oh.hash_array(np.arange(3, dtype=np.int64))
