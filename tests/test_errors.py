"""Bad input: the run stops before it starts with exit status != 0 and exactly one line
"picgas: error: <message>" on standard error that names the option (and the valid choices or
range), no PETSc traceback, no summary line, no output file (nor a temporary) left behind, and it
does so promptly (an error raised on some ranks only must not leave the others hanging).

Every case is given -pic_output out.h5 in its own temporary directory (except the missing
directory case, which names its own path), and small valid sizes first so that a bad value that
were silently accepted would still finish quickly and be reported as a failure, not a hang.

The corpus (CASES, FACE_CASES, RESTART_CASES, SETTER_CASES and the cases of their own below)
covers unknown names (values and options), out-of-range and non-numeric values, contradictory
options (more ranks than cells, inflow without a state, periodic at one end, a checkpoint named
like the output, a restart with other settings than its checkpoint, an adaptive grid or
resampling with the Lagrangian scheme, a face table with another grid type or cell count),
missing or unreadable options, reference and restart files, bad face tables (-pic_grid_faces:
missing, not numbers, not increasing, not spanning the domain, too short), truncated, foreign
and corrupted restart files, and output or checkpoint paths in a missing directory. A value's
range is checked once, by its setter: SETTER_CASES gives the same bad value to the setter through
the C API and as an option, and the two messages must be the same.
"""
import os
import re
import shutil
import tempfile
from pathlib import Path

import h5py
import numpy as np
import pytest

from conftest import MPI_ENV, SANITIZER, VALGRIND, Result, check_sanitizer_logs, command, run, sanitizer_env, slow_except_ids

TIMEOUT = 60
SMALL = ["-pic_da_grid_x", 20, "-pic_ppc", 5]  # later occurrences of an option override these

CASES = [
    # (id, options, ranks, fragments that the error line must contain)
    ("scene-unknown", ["-pic_scene", "foo"], 1, ["'foo'", "-pic_scene", "blastwave, sod, vacuum"]),
    ("scheme-unknown", ["-pic_scheme", "bar"], 1, ["'bar'", "-pic_scheme", "classic, individual"]),
    ("interp-unknown", ["-pic_interp", "cubic"], 1, ["'cubic'", "-pic_interp", "linear, quadratic"]),
    ("density-update-unknown", ["-pic_density_update", "foo"], 1, ["'foo'", "-pic_density_update", "exp, volume"]),
    ("move-velocity-unknown", ["-pic_move_velocity", "foo"], 1, ["'foo'", "-pic_move_velocity", "average, new"]),
    ("ppc-0", ["-pic_ppc", 0], 1, ["-pic_ppc", "at least 1"]),
    ("ppc-negative", ["-pic_ppc", -1], 1, ["-pic_ppc", "at least 1"]),
    ("cells-1", ["-pic_da_grid_x", 1], 1, ["-pic_da_grid_x", "at least 2"]),
    ("cells-1-on-2-ranks", ["-pic_da_grid_x", 1], 2, ["-pic_da_grid_x"]),
    ("cells-2-on-3-ranks", ["-pic_da_grid_x", 2], 3, ["-pic_da_grid_x", "3 ranks"]),
    ("cfl-0", ["-pic_cfl", 0], 1, ["-pic_cfl", "0 < cfl < 1"]),
    ("cfl-1", ["-pic_cfl", 1], 1, ["-pic_cfl", "0 < cfl < 1"]),
    ("cfl-1.5", ["-pic_cfl", 1.5], 1, ["-pic_cfl", "0 < cfl < 1"]),
    ("gamma-1", ["-pic_gamma", 1], 1, ["-pic_gamma", "gamma > 1"]),
    ("gamma-0.5", ["-pic_gamma", 0.5], 1, ["-pic_gamma", "gamma > 1"]),
    ("visc-linear-negative", ["-pic_visc_linear", -1], 1, ["-pic_visc_linear", ">= 0"]),
    ("visc-quadratic-negative", ["-pic_visc_quadratic", -0.5], 1, ["-pic_visc_quadratic", ">= 0"]),
    ("ppc-not-a-number", ["-pic_ppc", "abc"], 1, ["-pic_ppc", "abc"]),
    ("cfl-not-a-number", ["-pic_cfl", "x"], 1, ["-pic_cfl", "'x'"]),
    ("options-file-missing", ["-options_file", "no-such-file.opts"], 1, ["-options_file", "no-such-file.opts"]),
    ("ts-type-euler", ["-pic_ts_type", "euler"], 1, ["-pic_ts_type euler: it must be 'pic'"]),
    # PETSc's own message named neither the option nor the one choice: "Unknown TS type: bogus"
    ("ts-type-unknown", ["-pic_ts_type", "bogus"], 1, ["-pic_ts_type bogus: it must be 'pic'"]),
    ("ts-type-empty", ["-pic_ts_type", ""], 1, ["-pic_ts_type needs a value", "it must be 'pic'"]),
    ("ts-adapt-type-empty", ["-pic_ts_adapt_type", ""], 1, ["-pic_ts_adapt_type needs a value", "it must be 'cfl'"]),
    ("ts-exact-final-time-empty", ["-pic_ts_exact_final_time", ""], 1, ["-pic_ts_exact_final_time needs a value", "matchstep"]),
    ("adapt-dt-max-overflows", ["-pic_ts_adapt_dt_max", "1e400"], 1, ["-pic_ts_adapt_dt_max '1e400' is out of range", "finite", "> 0"]),
    ("adapt-dt-max-zero", ["-pic_ts_adapt_dt_max", "0"], 1, ["-pic_ts_adapt_dt_max '0' is out of range", "> 0"]),
    ("adapt-dt-min-negative", ["-pic_ts_adapt_dt_min", "-1e-3"], 1, ["-pic_ts_adapt_dt_min '-1e-3' is out of range", ">= 0"]),
    ("scene-unknown-on-2-ranks", ["-pic_scene", "foo"], 2, ["-pic_scene", "blastwave, sod, vacuum"]),
    ("eos-unknown", ["-pic_eos", "vdw"], 1, ["'vdw'", "-pic_eos", "ideal, stiffened"]),
    ("visc-type-unknown", ["-pic_visc_type", "foo"], 1, ["'foo'", "-pic_visc_type", "standard, none"]),
    ("pinf-negative", ["-pic_eos", "stiffened", "-pic_eos_pinf", -1], 1, ["-pic_eos_pinf", ">= 0"]),
    ("pinf-not-a-number", ["-pic_eos", "stiffened", "-pic_eos_pinf", "abc"], 1, ["-pic_eos_pinf", "'abc'"]),
    ("stiffened-vacuum-exact", ["-pic_scene", "vacuum", "-pic_eos", "stiffened", "-pic_eos_pinf", 1, "-pic_reference", "exact"], 1,
     ["vacuum", "-pic_reference none"]),
    # unknown names
    ("bc-unknown", ["-pic_bc_right", "open"], 1, ["'open'", "-pic_bc_right", "wall, outflow, inflow, periodic"]),
    ("option-unknown", ["-pic_clf", 0.3], 1, ["-pic_clf", "-help lists the options"]),
    ("option-of-another-scene", ["-pic_riemann_left", "1,0,1"], 1, ["-pic_riemann_left", "-help lists the options"]),
    ("option-of-another-scheme", ["-pic_lagrange_predictor", 0], 2, ["-pic_lagrange_predictor"]),
    # out of range
    ("ppc-too-many-particles", ["-pic_ppc", 200000000], 1, ["-pic_da_grid_x 20", "-pic_ppc 200000000", "32-bit"]),
    ("domain-empty", ["-pic_domain", "1,0"], 1, ["-pic_domain", "xmin < xmax"]),
    ("domain-one-number", ["-pic_domain", "1"], 1, ["-pic_domain", "two numbers"]),
    ("inflow-negative-density", ["-pic_bc_left", "inflow", "-pic_inflow_left", "-1,0,1"], 1, ["-pic_inflow_left", "rho > 0"]),
    ("inflow-two-numbers", ["-pic_bc_left", "inflow", "-pic_inflow_left", "1,2"], 1, ["-pic_inflow_left", "three numbers"]),
    ("max-time-negative", ["-pic_ts_max_time", -1], 1, ["-pic_ts_max_time", "> 0"]),
    ("max-reject-negative", ["-pic_ts_max_reject", -1], 1, ["-pic_ts_max_reject", "0 <= N <= 60"]),
    ("checkpoint-interval-0", ["-pic_checkpoint_interval", 0], 1, ["-pic_checkpoint_interval", "at least 1"]),
    ("checkpoint-time-negative", ["-pic_checkpoint_time", -0.1], 1, ["-pic_checkpoint_time", "> 0"]),
    # not a number
    ("cells-not-a-number", ["-pic_da_grid_x", "abc"], 1, ["-pic_da_grid_x", "'abc'", "not an integer"]),
    ("gamma-not-a-number", ["-pic_gamma", "air"], 1, ["-pic_gamma", "'air'", "not a number"]),
    ("inflow-not-numbers", ["-pic_bc_left", "inflow", "-pic_inflow_left", "1,x,1"], 1, ["-pic_inflow_left", "'1,x,1'"]),
    ("max-time-not-a-number", ["-pic_ts_max_time", "soon"], 1, ["-pic_ts_max_time", "'soon'", "not a number"]),
    ("max-steps-not-a-number", ["-pic_ts_max_steps", "many"], 1, ["-pic_ts_max_steps", "'many'", "not an integer"]),
    ("max-time-no-value", ["-pic_ts_max_time"], 1, ["-pic_ts_max_time", "needs a value"]),
    ("checkpoint-interval-not-a-number", ["-pic_checkpoint_interval", "often"], 2, ["-pic_checkpoint_interval", "'often'"]),
    # contradictory
    ("inflow-without-state", ["-pic_scene", "sod", "-pic_bc_left", "inflow"], 1, ["-pic_bc_left inflow", "-pic_inflow_left"]),
    ("periodic-at-one-end", ["-pic_bc_left", "periodic"], 1, ["-pic_bc_left periodic", "both ends"]),
    ("inflow-state-at-a-wall", ["-pic_scene", "sod", "-pic_inflow_left", "1,0,1"], 1,
     ["-pic_inflow_left is the state that enters at an inflow end", "left end of this run is wall", "-pic_bc_left inflow"]),
    ("inflow-state-at-an-outflow-end", ["-pic_scene", "sod", "-pic_bc_right", "outflow", "-pic_inflow_right", "1,0,1"], 2,
     ["-pic_inflow_right", "right end of this run is outflow"]),
    ("stretch-on-a-uniform-grid", ["-pic_grid_stretch", 1.01], 1,
     ["-pic_grid_stretch is a parameter of -pic_grid stretched", "grid is uniform"]),
    ("adaptive-parameter-on-a-stretched-grid", ["-pic_grid", "stretched", "-pic_grid_ratio", 1.1], 1,
     ["-pic_grid_ratio is a parameter of -pic_grid adaptive", "grid is stretched"]),
    ("lagrange-with-vacuum", ["-pic_scene", "vacuum", "-pic_scheme", "lagrange"], 1, ["-pic_scheme lagrange", "vacuum"]),
    ("checkpoint-file-is-the-output", ["-pic_checkpoint_file", "out.h5"], 1, ["-pic_checkpoint_file 'out.h5'", "-pic_output"]),
    ("reference-exact-without-solution", ["-pic_scene", "blastwave", "-pic_reference", "exact"], 1, ["-pic_reference exact", "no exact solution"]),
    # missing or unreadable files
    ("options-file-is-a-directory", ["-options_file", "."], 1, ["-options_file", "'.'", "not a regular file"]),
    ("reference-file-missing", ["-pic_scene", "sod", "-pic_reference", "nofile.h5"], 1, ["-pic_reference", "'nofile.h5'", "No such file"]),
    ("restart-file-missing", ["-pic_restart", "nofile.h5"], 1, ["-pic_restart", "'nofile.h5'", "No such file"]),
    ("restart-file-missing-on-2-ranks", ["-pic_restart", "nofile.h5"], 2, ["-pic_restart", "'nofile.h5'"]),
    ("restart-file-is-a-directory", ["-pic_restart", "."], 1, ["-pic_restart", "'.'", "not a regular file"]),
    ("output-is-a-directory", ["-pic_output", "."], 1, ["-pic_output", "'.'", "is a directory, not a regular file"]),
    ("checkpoint-into-missing-directory", ["-pic_checkpoint_file", "no-such-dir/ck.h5"], 1, ["-pic_checkpoint_file", "'no-such-dir/ck.h5'", "No such file"]),
    # grids (src/grid.c, PICGridSetFromOptions in src/gridcreate.c); the face tables are FACE_CASES below
    ("grid-unknown", ["-pic_grid", "fancy"], 1, ["'fancy'", "-pic_grid", "uniform, stretched, adaptive"]),
    ("grid-unknown-on-2-ranks", ["-pic_grid", "fancy"], 2, ["'fancy'", "-pic_grid", "uniform, stretched, adaptive"]),
    ("grid-ratio-1", ["-pic_grid", "adaptive", "-pic_grid_ratio", 1], 1, ["-pic_grid_ratio", "> 1"]),
    ("grid-min-width-1.5", ["-pic_grid", "adaptive", "-pic_grid_min_width", 1.5], 1, ["-pic_grid_min_width 1.5", "0 < f < 1"]),
    ("grid-min-width-0", ["-pic_grid", "adaptive", "-pic_grid_min_width", 0], 1, ["-pic_grid_min_width", "0 < f < 1"]),
    ("grid-stretch-negative", ["-pic_grid", "stretched", "-pic_grid_stretch", -2], 1, ["-pic_grid_stretch", "> 0"]),
    ("grid-stretch-too-strong", ["-pic_grid", "stretched", "-pic_grid_stretch", 10], 1, ["-pic_grid_stretch", "20 cells", "at most 1e12"]),
    ("grid-stretch-not-a-number", ["-pic_grid", "stretched", "-pic_grid_stretch", "wide"], 1, ["-pic_grid_stretch", "'wide'"]),
    ("grid-interval-0", ["-pic_grid", "adaptive", "-pic_grid_interval", 0], 1, ["-pic_grid_interval", "at least 1"]),
    ("grid-relax-0", ["-pic_grid", "adaptive", "-pic_grid_relax", 0], 1, ["-pic_grid_relax", "0 < f <= 1"]),
    ("grid-alpha-negative", ["-pic_grid", "adaptive", "-pic_grid_alpha", -1], 1, ["-pic_grid_alpha", ">= 0"]),
    ("grid-smooth-negative", ["-pic_grid", "adaptive", "-pic_grid_smooth", -1], 1, ["-pic_grid_smooth", "0 <= passes <= 1000"]),
    # 1e9 passes ran for minutes in the set-up (a pass over the cells each)
    ("grid-smooth-huge", ["-pic_grid", "adaptive", "-pic_grid_smooth", 1000000000], 1, ["-pic_grid_smooth 1000000000 is out of range", "<= 1000"]),
    # cells narrower than the spacing of doubles there: the faces coincided and the run ended with
    # nonsense (particle volume 18 times the domain's) and exit status 0
    ("domain-below-the-resolution-of-x", ["-pic_domain", "1e16,10000000000000002"], 1, ["domain [10000000000000000, 10000000000000002]", "20 cells", "below 1e-10", "-pic_domain"]),
    ("grid-adaptive-with-lagrange", ["-pic_scene", "sod", "-pic_grid", "adaptive", "-pic_scheme", "lagrange"], 1,
     ["-pic_grid adaptive", "particle scheme", "'lagrange'"]),
    ("ppc-max-below-twice-min", ["-pic_ppc_max", 3, "-pic_ppc_min", 2], 1, ["-pic_ppc_max 3", "twice -pic_ppc_min (2)"]),
    ("ppc-min-negative", ["-pic_ppc_min", -1], 1, ["-pic_ppc_min", ">= 0"]),
    ("sedov-width-below-first-particle", ["-pic_scene", "sedov", "-pic_sedov_width", 1e-9], 1, ["-pic_sedov_width 1e-09", "first particle"]),
    ("sedov-width-below-first-particle-on-2-ranks", ["-pic_scene", "sedov", "-pic_sedov_width", 1e-9], 2, ["-pic_sedov_width 1e-09", "first particle"]),
    # values missing, too large for 64-bit or 32-bit integers, of the wrong count
    ("cfl-no-value-last", ["-pic_cfl"], 1, ["-pic_cfl needs a value", "0 < alpha < 1"]),
    ("cfl-no-value-before-option", ["-pic_cfl", "-pic_ppc", 5], 1, ["-pic_cfl needs a value"]),
    ("ppc-empty", ["-pic_ppc", ""], 1, ["-pic_ppc needs a value"]),
    ("ppc-wraps-32-bit", ["-pic_ppc", 4294967299], 1, ["-pic_ppc 4294967299 is out of range", "at most 268435455"]),
    ("ppc-ten-digits", ["-pic_ppc", 9999999999], 1, ["-pic_ppc 9999999999 is out of range"]),
    ("ppc-beyond-64-bit", ["-pic_ppc", "99999999999999999999999"], 1, ["-pic_ppc 99999999999999999999999 is out of range"]),
    ("cells-wraps-32-bit", ["-pic_da_grid_x", 4294967298], 1, ["-pic_da_grid_x 4294967298 is out of range"]),
    ("cells-wraps-on-2-ranks", ["-pic_da_grid_x", 4294967298], 2, ["-pic_da_grid_x 4294967298 is out of range"]),
    ("max-steps-wraps-32-bit", ["-pic_ts_max_steps", 4294967306], 1, ["-pic_ts_max_steps 4294967306 is out of range", "2147483647"]),
    ("max-reject-wraps-32-bit", ["-pic_ts_max_reject", 2147483648], 1, ["-pic_ts_max_reject 2147483648 is out of range", "0 <= N <= 60"]),
    ("checkpoint-interval-wraps", ["-pic_checkpoint_interval", 4294967297], 1, ["-pic_checkpoint_interval 4294967297 is out of range"]),
    ("checkpoint-interval-exponent", ["-pic_checkpoint_interval", "1e3"], 1, ["-pic_checkpoint_interval '1e3' is not an integer"]),
    ("balance-interval-wraps", ["-pic_balance_interval", -4294967295], 1, ["-pic_balance_interval -4294967295 is out of range"]),
    ("grid-smooth-wraps", ["-pic_grid", "adaptive", "-pic_grid_smooth", 4294967296], 1, ["-pic_grid_smooth 4294967296 is out of range"]),
    ("da-refine-refused", ["-pic_da_refine", 1], 1, ["-pic_da_refine is not used by picgas's grid", "-pic_da_grid_x"]),
    ("da-processors-wraps", ["-pic_da_processors_x", 4294967297], 1, ["-pic_da_processors_x 4294967297 is out of range"]),
    # the DMDA's layout is picgas's own: other values were range-checked, then ignored (exit status 0)
    ("da-processors-not-the-ranks", ["-pic_da_processors_x", 7], 1, ["-pic_da_processors_x 7 is out of range", "number of ranks, 1"]),
    ("da-processors-not-the-ranks-on-2-ranks", ["-pic_da_processors_x", 5], 2, ["-pic_da_processors_x 5 is out of range", "number of ranks, 2"]),
    ("da-overlap-nonzero", ["-pic_da_overlap", 3], 1, ["-pic_da_overlap 3 is out of range", "must be 0"]),
    # PetscOptionsEnum() took an empty value as no change
    ("materials-strain-empty", ["-pic_scene", "helium_air", "-pic_materials_strain", ""], 1, ["-pic_materials_strain needs a value", "uniform bulk"]),
    ("ts-init-time-refused", ["-pic_ts_init_time", 0.1], 1, ["-pic_ts_init_time is not used", "-pic_ts_max_time"]),
    ("ts-dt-refused", ["-pic_ts_dt", 1e-3], 1, ["-pic_ts_dt is not used", "the CFL bound"]),
    ("ts-time-span-refused", ["-pic_ts_time_span", "0,0.1,0.2"], 1, ["-pic_ts_time_span is not used"]),
    ("ts-rhs-jacobian-test-refused", ["-pic_ts_rhs_jacobian_test_mult"], 1, ["-pic_ts_rhs_jacobian_test_mult is not used"]),
    ("ts-dmswarm-moments-refused", ["-pic_ts_dmswarm_monitor_moments"], 2, ["-pic_ts_dmswarm_monitor_moments is not used"]),
    ("ts-adjoint-refused", ["-pic_ts_adjoint_solve"], 1, ["-pic_ts_adjoint_solve is not used"]),
    ("ts-exact-final-time-interpolate", ["-pic_ts_exact_final_time", "interpolate"], 1, ["-pic_ts_exact_final_time interpolate", "matchstep"]),
    ("ts-exact-final-time-stepover", ["-pic_ts_exact_final_time", "stepover"], 1, ["-pic_ts_exact_final_time stepover", "matchstep"]),
    ("ts-adapt-type-basic", ["-pic_ts_adapt_type", "basic"], 1, ["-pic_ts_adapt_type basic", "CFL bound", "-pic_cfl"]),
    ("dm-vec-type-refused", ["-pic_dm_vec_type", "cuda"], 1, ["-pic_dm_vec_type is not used by picgas's grid"]),
    ("cfl-overflows", ["-pic_cfl", "1e999"], 1, ["-pic_cfl '1e999' is not a finite number"]),
    ("cfl-nan", ["-pic_cfl", "nan"], 1, ["-pic_cfl 'nan' is not a finite number"]),
    ("max-time-inf", ["-pic_ts_max_time", "inf"], 1, ["-pic_ts_max_time", "inf"]),
    ("domain-infinite", ["-pic_domain", "0,inf"], 1, ["-pic_domain '0,inf' is not 2 finite numbers"]),
    ("domain-nan", ["-pic_domain", "nan,1"], 2, ["-pic_domain 'nan,1' is not 2 finite numbers"]),
    ("ppc-min-too-many-for-memory", ["-pic_ppc_min", 100000000], 1, ["out of memory", "-pic_ppc_min 100000000"]),
    ("ppc-min-beyond-32-bit", ["-pic_ppc_min", 4294967296], 1, ["-pic_ppc_min 4294967296 is out of range"]),
    ("checkpoint-file-none", ["-pic_checkpoint_file", "none"], 1, ["-pic_checkpoint_file none", "give a file name"]),
    ("cfl-far-too-small", ["-pic_cfl", 1e-6], 1, ["-pic_max_steps_needed", "raise -pic_cfl"]),
    ("domain-far-too-small", ["-pic_domain", "0,1e-5"], 1, ["-pic_max_steps_needed", "-pic_domain"]),
    ("sedov-energy-far-too-large", ["-pic_scene", "sedov", "-pic_sedov_energy", 1e9], 1, ["-pic_max_steps_needed", "-pic_sedov_energy"]),
    ("domain-three-numbers", ["-pic_domain", "0,1,2"], 1, ["-pic_domain '0,1,2' has 3 numbers", "two numbers"]),
    ("domain-no-value", ["-pic_domain"], 1, ["-pic_domain needs a value"]),
    ("inflow-four-numbers", ["-pic_bc_left", "inflow", "-pic_inflow_left", "1,0,1,2"], 1, ["-pic_inflow_left '1,0,1,2' has 4 numbers"]),
    ("riemann-state-four-numbers", ["-pic_scene", "riemann", "-pic_riemann_left", "1,0,1,5"], 1, ["-pic_riemann_left '1,0,1,5' has 4 numbers"]),
    ("riemann-x0-no-value", ["-pic_scene", "riemann", "-pic_riemann_x0"], 1, ["-pic_riemann_x0 needs a value"]),
    ("pinf-no-value", ["-pic_eos", "stiffened", "-pic_eos_pinf"], 1, ["-pic_eos_pinf needs a value"]),
    ("sedov-energy-no-value", ["-pic_scene", "sedov", "-pic_sedov_energy", ""], 1, ["-pic_sedov_energy needs a value"]),
    ("scene-empty", ["-pic_scene", ""], 1, ["-pic_scene needs a value"]),
    ("scheme-empty", ["-pic_scheme", ""], 1, ["-pic_scheme needs a value"]),
    ("bc-empty", ["-pic_bc_left", ""], 1, ["-pic_bc_left needs a value"]),
    ("output-empty", ["-pic_output", ""], 1, ["-pic_output needs a value", "none"]),
    ("reference-empty", ["-pic_reference", ""], 1, ["-pic_reference needs a value"]),
    ("restart-empty", ["-pic_restart", ""], 1, ["-pic_restart needs a value"]),
    ("restart-no-value-on-2-ranks", ["-pic_restart"], 2, ["-pic_restart needs a value"]),
    ("checkpoint-file-empty", ["-pic_checkpoint_file", ""], 1, ["-pic_checkpoint_file needs a value"]),
    ("grid-faces-empty", ["-pic_grid", "stretched", "-pic_grid_faces", ""], 1, ["-pic_grid_faces needs a value"]),
    ("max-time-empty", ["-pic_ts_max_time", ""], 1, ["-pic_ts_max_time needs a value"]),
    ("output-path-too-long", ["-pic_output", "x" * 1001], 1, ["-pic_output", "1001 characters long", "at most 1000"]),
    ("restart-path-too-long", ["-pic_restart", "y" * 5000], 1, ["-pic_restart", "5000 characters long", "at most 1000"]),
    ("ppc-min-with-lagrange", ["-pic_scene", "sod", "-pic_scheme", "lagrange", "-pic_ppc_min", 2], 2,
     ["-pic_ppc_min", "'lagrange'"]),
]


def check_failed_cleanly(res, fragments):
    assert res.returncode != 0, "bad input accepted:\n%s" % res.stdout
    lines = [ln for ln in res.stderr.splitlines() if ln.startswith("picgas: error:")]
    assert len(lines) == 1, "expected one 'picgas: error:' line on stderr, got:\n%s" % res.stderr
    for frag in fragments:
        assert frag in lines[0], "%r not in %r" % (frag, lines[0])
    assert "PETSC ERROR" not in res.stderr, res.stderr
    assert "(null)" not in lines[0]
    assert not [ln for ln in res.stdout.splitlines() if ln.startswith("picgas:") and "steps=" in ln], res.stdout
    return lines[0]


def listing(d):
    return sorted(str(p.relative_to(d)) for p in Path(d).rglob("*"))


@pytest.mark.parametrize("args,ranks,fragments", slow_except_ids(CASES, "scene-unknown"))
def test_bad_input(tmp_path, args, ranks, fragments):
    out = tmp_path / "out.h5"
    res = run(SMALL + ["-pic_output", "out.h5"] + args, ranks=ranks, cwd=tmp_path, check=False, timeout=TIMEOUT)
    check_failed_cleanly(res, fragments)
    assert not out.exists()
    assert not list(tmp_path.glob("*.tmp"))
    assert listing(tmp_path) == [], listing(tmp_path)


# ---------------------------------------------------------------------------------------------
# Bad face tables (-pic_grid_faces FILE). The table is written to a directory of its own (the run's
# directory must stay empty); FILE in the options and fragments stands for its path.

FACE_CASES = [
    # (id, the file's text (None: no file), options, ranks, fragments)
    ("faces-missing-file", None, [], 1, ["-pic_grid_faces", "FILE", "cannot be read", "No such file"]),
    ("faces-missing-file-on-2-ranks", None, [], 2, ["-pic_grid_faces", "FILE", "No such file"]),
    ("faces-not-a-number", "0 0.25\n0.5 abc 1\n", [], 1, ["-pic_grid_faces", "FILE", "line 2", "'abc' is not a number"]),
    ("faces-not-a-number-on-2-ranks", "0 0.25\n0.5 abc 1\n", [], 2, ["-pic_grid_faces", "FILE", "'abc' is not a number"]),
    ("faces-nan", "0 0.5 nan 1\n", [], 1, ["-pic_grid_faces", "'nan' is not a number"]),
    ("faces-decreasing", "0 0.5 0.4 1\n", [], 1, ["-pic_grid_faces", "FILE", "face 2 (x = 0.4)", "face 1 (x = 0.5)", "faces must increase"]),
    ("faces-cell-too-narrow", "0 0.5 0.5000000000000001 1\n", [], 1, ["face table", "at most 1e12 times the narrowest"]),
    ("faces-repeated", "0 0.5 0.5 1\n", [], 2, ["face 2", "faces must increase"]),
    ("faces-short-of-the-domain", "0 0.3 0.6 0.9\n", [], 1, ["face table spans [0, 0.9", "domain is [0, 1]", "-pic_domain"]),
    ("faces-beyond-the-domain", "-0.5 0.5 1\n", [], 1, ["face table spans [-0.5, 1]", "domain is [0, 1]"]),
    ("faces-too-few", "0 1\n", [], 1, ["-pic_grid_faces", "FILE", "2 face positions", "at least 3"]),
    ("faces-empty", "# nothing\n", [], 1, ["-pic_grid_faces", "FILE", "0 face positions"]),
    ("faces-and-another-cell-count", "0 0.25 0.5 0.75 1\n", ["-pic_da_grid_x", 20], 1, ["5 faces (4 cells)", "20 cells", "-pic_da_grid_x"]),
    ("faces-with-grid-adaptive", "0 0.25 0.5 0.75 1\n", ["-pic_grid", "adaptive"], 1, ["-pic_grid adaptive", "-pic_grid_faces", "FILE", "-pic_grid stretched"]),
    ("faces-with-grid-uniform", "0 0.25 0.5 0.75 1\n", ["-pic_grid", "uniform"], 1, ["-pic_grid uniform", "-pic_grid_faces", "-pic_grid stretched"]),
]


@pytest.mark.parametrize("text,args,ranks,fragments", slow_except_ids(FACE_CASES, "faces-not-a-number"))
def test_bad_face_table(tmp_path_factory, tmp_path, text, args, ranks, fragments):
    table = tmp_path_factory.mktemp("faces") / "faces.txt"
    if text is not None:
        table.write_text(text)
    sub = lambda a: str(table) if a == "FILE" else a  # noqa: E731
    # no -pic_da_grid_x of SMALL: the table gives the cell count (a case may add one)
    res = run(["-pic_ppc", 5, "-pic_output", "out.h5", "-pic_grid", "stretched", "-pic_grid_faces", table] + [sub(a) for a in args],
              ranks=ranks, cwd=tmp_path, check=False, timeout=TIMEOUT)
    check_failed_cleanly(res, [f.replace("FILE", "'%s'" % table) for f in fragments])
    assert listing(tmp_path) == [], listing(tmp_path)
    assert listing(table.parent) == ([] if text is None else ["faces.txt"])


# ---------------------------------------------------------------------------------------------
# Bad restart files. A valid checkpoint of the SMALL sod run (step 10) is made once; each case
# makes its own bad copy as ck.h5 (or uses the valid one with options that contradict it). The
# run must refuse it with one message naming -pic_restart, the file and what is wrong, and leave
# the directory as it was (no output, no checkpoint, no temporary file).

def _mix(z):
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


def _checksum(values, name):
    """The checkpoint checksum of dataset name (src/checkpoint.c): the sum over its values of
    splitmix64(bits + golden * (index + 1)), plus the same sum over the characters of its path,
    mod 2^64, as 16 hex digits."""
    b = np.ascontiguousarray(values, dtype=np.float64).ravel().view(np.uint64)
    c = np.frombuffer(name.encode(), dtype=np.uint8).astype(np.uint64)
    with np.errstate(over="ignore"):
        golden = np.uint64(0x9E3779B97F4A7C15)
        z = _mix(b + golden * (np.arange(b.size, dtype=np.uint64) + np.uint64(1)))
        w = _mix(c + golden * (np.arange(c.size, dtype=np.uint64) + np.uint64(1)))
        return "%016x" % int(np.sum(z, dtype=np.uint64) + np.sum(w, dtype=np.uint64))


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory):
    """(checkpoint, output) of the SMALL sod run stopped after 10 steps."""
    d = tmp_path_factory.mktemp("ck")
    run(SMALL + ["-pic_scene", "sod", "-pic_checkpoint_interval", 10, "-pic_checkpoint_file", "ck.h5",
                 "-pic_ts_max_steps", 10, "-pic_output", "out.h5"], cwd=d, timeout=TIMEOUT)
    return d / "ck.h5", d / "out.h5"


def _copy(src, d, name="ck.h5"):
    shutil.copyfile(src, d / name)
    return d / name


def _truncated(ck, out, d):
    data = Path(ck).read_bytes()
    (d / "ck.h5").write_bytes(data[: len(data) // 2])


def _text(ck, out, d):
    (d / "ck.h5").write_text("-pic_scene sod\n")


def _output(ck, out, d):
    _copy(out, d)


def _foreign(ck, out, d):
    with h5py.File(d / "ck.h5", "w") as f:
        f["data"] = np.arange(10.0)
        f.attrs["format"] = "something else"


def _flipped_value(ck, out, d):
    """one bit of one particle energy flipped in the file's bytes (bit rot)"""
    p = _copy(ck, d)
    with h5py.File(p, "r") as f:
        ds = f["particles/e"]
        offset = ds.id.get_offset()
        if offset is None:
            offset = ds.id.get_chunk_info(0).byte_offset
    with open(p, "r+b") as fh:
        fh.seek(offset + 8 * 7 + 3)
        b = fh.read(1)
        fh.seek(offset + 8 * 7 + 3)
        fh.write(bytes([b[0] ^ 0x10]))


def _garbage_block(ck, out, d):
    """4 kB of random bytes over the middle of the file"""
    p = _copy(ck, d)
    data = bytearray(p.read_bytes())
    mid = len(data) // 2
    data[mid:mid + 4096] = np.random.default_rng(7).integers(0, 256, 4096, dtype=np.uint8).tobytes()
    p.write_bytes(bytes(data))


def _newer_version(ck, out, d):
    p = _copy(ck, d)
    with h5py.File(p, "r+") as f:
        f.attrs["format_version"] = np.int32(5)


def _attribute(name, value):
    """a root attribute changed, everything else (the datasets' checksums) intact"""
    def make(ck, out, d):
        p = _copy(ck, d)
        with h5py.File(p, "r+") as f:
            old = f.attrs[name]
            f.attrs[name] = np.asarray(value, dtype=np.asarray(old).dtype) if not isinstance(value, bytes) else value
    return make


def _no_attribute_checksum(ck, out, d):
    p = _copy(ck, d)
    with h5py.File(p, "r+") as f:
        del f.attrs["attributes_checksum"]


def _missing_dataset(ck, out, d):
    p = _copy(ck, d)
    with h5py.File(p, "r+") as f:
        del f["checkpoint/acc"]


def _counts_tampered(ck, out, d):
    """particle counts that do not add up, with a matching checksum (so only the sum can tell)"""
    p = _copy(ck, d)
    with h5py.File(p, "r+") as f:
        ds = f["checkpoint/particle_counts"]
        v = ds[...] - 1
        ds[...] = v
        ds.attrs["checksum"] = np.bytes_(_checksum(v, "/checkpoint/particle_counts"))


def _particle_outside(ck, out, d):
    """a particle beyond the domain, with a matching checksum"""
    p = _copy(ck, d)
    with h5py.File(p, "r+") as f:
        ds = f["particles/x"]
        v = ds[...]
        v[5] = 2.0
        ds[...] = v
        ds.attrs["checksum"] = np.bytes_(_checksum(v, "/particles/x"))


def _swapped(ck, out, d):
    """/particles/m and /particles/e exchanged, each with its own checksum attribute"""
    p = _copy(ck, d)
    with h5py.File(p, "r+") as f:
        f.move("particles/m", "particles/tmp")
        f.move("particles/e", "particles/m")
        f.move("particles/tmp", "particles/e")


def _linked(kind):
    """/particles/u replaced by a link to /particles/x (soft, hard) or to another file's dataset"""
    def make(ck, out, d):
        p = _copy(ck, d)
        with h5py.File(p, "r+") as f:
            u = f["particles/u"][...]
            del f["particles/u"]
            if kind == "soft":
                f["particles/u"] = h5py.SoftLink("/particles/x")
            elif kind == "hard":
                f["particles/u"] = f["particles/x"]
            else:
                with h5py.File(d / "other.h5", "w") as g:
                    g["u"] = u
                f["particles/u"] = h5py.ExternalLink("other.h5", "/u")
    return make


def _valid(ck, out, d):
    _copy(ck, d)


RESTART_CASES = [
    # (id, make the file, options, ranks, fragments (a tuple: any one of them))
    ("truncated", _truncated, [], 1, ["-pic_restart 'ck.h5'", "truncated"]),
    ("truncated-on-2-ranks", _truncated, [], 2, ["-pic_restart 'ck.h5'", "truncated"]),
    ("not-hdf5", _text, [], 1, ["-pic_restart 'ck.h5'", "not an HDF5 file"]),
    ("an-output-file", _output, [], 1, ["-pic_restart 'ck.h5'", "a picgas output, not a checkpoint", "-pic_checkpoint_file"]),
    ("foreign-hdf5", _foreign, [], 1, ["-pic_restart 'ck.h5'", "not a picgas checkpoint"]),
    ("flipped-bit", _flipped_value, [], 1, ["-pic_restart 'ck.h5'", "corrupted", "/particles/e"]),
    ("garbage-block", _garbage_block, [], 1, ["-pic_restart 'ck.h5'", ("corrupted", "damaged")]),
    ("newer-format-version", _newer_version, [], 1, ["-pic_restart 'ck.h5'", "format version 5", "versions 2 to 4"]),
    # root attributes: covered by attributes_checksum
    ("attribute-time-changed", _attribute("time", 0.5), [], 1, ["-pic_restart 'ck.h5'", "corrupted", "root attributes"]),
    ("attribute-step-changed", _attribute("step", 3), [], 2, ["-pic_restart 'ck.h5'", "corrupted", "root attributes"]),
    ("attribute-gamma-changed", _attribute("gamma", 1.6), ["-pic_gamma", 1.6], 1, ["-pic_restart 'ck.h5'", "corrupted", "root attributes"]),
    ("attribute-scheme-changed", _attribute("scheme", b"classic"), [], 1, ["-pic_restart 'ck.h5'", "corrupted", "root attributes"]),
    ("attribute-checksum-missing", _no_attribute_checksum, [], 1, ["-pic_restart 'ck.h5'", "attributes_checksum", "missing"]),
    ("missing-dataset", _missing_dataset, [], 2, ["-pic_restart 'ck.h5'", "no dataset /checkpoint/acc"]),
    ("counts-do-not-add-up", _counts_tampered, [], 1, ["-pic_restart 'ck.h5'", "add up to"]),
    ("particle-outside-domain", _particle_outside, [], 1, ["-pic_restart 'ck.h5'", "/particles/x[5] = 2", "out of range"]),
    ("other-scheme", _valid, ["-pic_scheme", "classic"], 1, ["-pic_restart 'ck.h5'", "-pic_scheme individual", "-pic_scheme classic"]),
    ("other-cells", _valid, ["-pic_da_grid_x", 30], 2, ["-pic_restart 'ck.h5'", "-pic_da_grid_x 20", "-pic_da_grid_x 30"]),
    ("other-scene", _valid, ["-pic_scene", "blastwave"], 1, ["-pic_restart 'ck.h5'", "-pic_scene sod", "-pic_scene blastwave"]),
    ("other-gamma", _valid, ["-pic_gamma", 1.6], 1, ["-pic_restart 'ck.h5'", "-pic_gamma 1.4", "-pic_gamma 1.6"]),
    # every option that defines the problem must be the checkpoint's (it ran with -pic_scene sod,
    # -pic_da_grid_x 20, -pic_ppc 5 and the defaults)
    ("other-interp", _valid, ["-pic_interp", "quadratic"], 1, ["-pic_restart 'ck.h5'", "-pic_interp linear", "-pic_interp quadratic"]),
    ("other-move-velocity", _valid, ["-pic_move_velocity", "new"], 1, ["-pic_restart 'ck.h5'", "-pic_move_velocity average", "-pic_move_velocity new"]),
    ("other-density-update", _valid, ["-pic_density_update", "volume"], 1, ["-pic_restart 'ck.h5'", "written with -pic_density_update jacobian", "this run has -pic_density_update volume"]),
    ("other-pressure-average", _valid, ["-pic_pressure_average", "mass"], 1, ["-pic_restart 'ck.h5'", "written with -pic_pressure_average volume", "this run has -pic_pressure_average mass"]),
    ("other-domain", _valid, ["-pic_domain", "0,2"], 1, ["-pic_restart 'ck.h5'", "-pic_domain"]),
    ("other-ends", _valid, ["-pic_bc_right", "outflow"], 1, ["-pic_restart 'ck.h5'", "-pic_bc_right wall", "-pic_bc_right outflow"]),
    ("other-eos", _valid, ["-pic_eos", "stiffened"], 1, ["-pic_restart 'ck.h5'", "-pic_eos ideal", "-pic_eos stiffened"]),
    ("other-grid", _valid, ["-pic_grid", "stretched", "-pic_grid_stretch", 1.01], 1, ["-pic_restart 'ck.h5'", "-pic_grid"]),
    ("other-ppc-given-on-2-ranks", _valid, ["-pic_ppc", 6], 2, ["-pic_restart 'ck.h5'", "-pic_ppc 5", "-pic_ppc 6"]),
    ("final-time-before-checkpoint", _valid, ["-pic_ts_max_time", 1e-6], 1, ["-pic_ts_max_time 1e-06", "before the time of -pic_restart 'ck.h5'"]),
    ("step-limit-before-checkpoint", _valid, ["-pic_ts_max_steps", 5], 1, ["-pic_ts_max_steps 5", "before the step of -pic_restart 'ck.h5'", "at least 10"]),
    ("swapped-datasets", _swapped, [], 1, ["-pic_restart 'ck.h5'", "corrupted", "checksum of dataset"]),
    ("soft-link-dataset", _linked("soft"), [], 1, ["-pic_restart 'ck.h5'", "/particles/u is a link"]),
    ("external-link-dataset", _linked("external"), [], 1, ["-pic_restart 'ck.h5'", "/particles/u is a link"]),
    ("hard-link-dataset", _linked("hard"), [], 1, ["-pic_restart 'ck.h5'", "corrupted", "/particles/u"]),
]


@pytest.mark.parametrize("make,args,ranks,fragments", slow_except_ids(RESTART_CASES, "flipped-bit"))
def test_bad_restart(tmp_path, checkpoint, make, args, ranks, fragments):
    make(*checkpoint, tmp_path)
    before = listing(tmp_path)
    res = run(SMALL + ["-pic_restart", "ck.h5"] + args + ["-pic_output", "new.h5", "-pic_checkpoint_file", "new-ck.h5"],
              ranks=ranks, cwd=tmp_path, check=False, timeout=TIMEOUT)
    line = check_failed_cleanly(res, [f for f in fragments if isinstance(f, str)])
    for alt in [f for f in fragments if isinstance(f, tuple)]:
        assert any(a in line for a in alt), (alt, line)
    assert listing(tmp_path) == before


def test_checkpoint_checksums_are_as_documented(checkpoint):
    """Every dataset of a checkpoint carries the checksum of its values, as defined above; the
    valid checkpoint restarts (so each case above fails because of its one defect)."""
    ck, _ = checkpoint
    with h5py.File(ck, "r") as f:
        names = []
        f.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) else None)
        assert sorted(names) == ["checkpoint/acc", "checkpoint/cell_starts", "checkpoint/emin", "checkpoint/faces",
                                 "checkpoint/particle_counts", "particles/e", "particles/m", "particles/rho",
                                 "particles/u", "particles/x"]
        for n in names:
            want = f[n].attrs["checksum"]
            assert (want.decode() if isinstance(want, bytes) else str(want)) == _checksum(f[n][...], "/" + n.lstrip("/")), n
    d = ck.parent / "again"
    d.mkdir()
    res = run(["-pic_restart", ck, "-pic_output", d / "o.h5", "-pic_checkpoint_file", d / "c.h5"], cwd=d,
              timeout=TIMEOUT)
    assert res.summary["restart_step"] == 10 and res.summary["scene"] == "sod"


@pytest.mark.slow
def test_unknown_name_lists_exactly_the_choices(tmp_path):
    """The message lists the registered scenes, the same as -help does."""
    res = run(SMALL + ["-pic_scene", "foo"], cwd=tmp_path, check=False, timeout=TIMEOUT)
    line = check_failed_cleanly(res, ["-pic_scene"])
    m = re.search(r"choose one of (.*?)\s*$", line)
    assert m, line
    listed = m.group(1).split(", ")
    helptext = run(SMALL + ["-help"], cwd=tmp_path, check=False, timeout=TIMEOUT).stdout
    hm = re.search(r"-pic_scene <[^>]*>:.*\(one of\) (.*?) \(PICSetScene\)", helptext)
    assert hm, "no -pic_scene line in -help"
    assert listed == hm.group(1).split()
    assert {"blastwave", "sod", "vacuum"} <= set(listed)


# ---------------------------------------------------------------------------------------------
# One check per value, in its setter: a bad value given to the setter through the C API and the
# same value given as an option stop with the same message (the setter's, naming the option).
# The API side calls the setters of libpicgas in a Python process of its own (petsc4py
# initializes PETSc, ctypes calls the library); a failed setter returns its error code.

SETTER_CASES = [
    # (id, setter, its arguments after the object (i: PetscInt, d: PetscReal, D: PetscReal[]), the same as options)
    ("ppc", "PICSetParticlesPerCell", [("i", 0)], ["-pic_ppc", 0]),
    ("cells", "PICSetCells", [("i", 1)], ["-pic_da_grid_x", 1]),
    ("cfl", "PICSetCFL", [("d", 1.5)], ["-pic_cfl", 1.5]),
    ("gamma", "PICSetGamma", [("d", 0.5)], ["-pic_gamma", 0.5]),
    ("visc-linear", "PICSetViscosity", [("d", -1), ("d", 2)], ["-pic_visc_linear", -1]),
    ("visc-quadratic", "PICSetViscosity", [("d", 0.5), ("d", -0.5)], ["-pic_visc_quadratic", -0.5]),
    ("domain", "PICSetDomain", [("d", 1), ("d", 0)], ["-pic_domain", "1,0"]),
    ("final-time", "PICSetFinalTime", [("d", -1)], ["-pic_ts_max_time", -1]),
    ("balance-interval", "PICSetLoadBalance", [("i", -1), ("d", 1.03)], ["-pic_balance_interval", -1]),
    ("balance-threshold", "PICSetLoadBalance", [("i", 20), ("d", 0.5)], ["-pic_balance_threshold", 0.5]),
    ("inflow-state", "PICSetInflowState", [("i", 0), ("D", [0, 1, 1])], ["-pic_bc_left", "inflow", "-pic_inflow_left", "0,1,1"]),
    ("periodic-one-end", "PICSetBoundary", [("i", 3), ("i", 0)], ["-pic_bc_left", "periodic"]),  # PIC_BC_PERIODIC, PIC_BC_WALL
    ("stiffened-pinf", "PICEOSSetStiffenedGas", [("d", -1)], ["-pic_eos", "stiffened", "-pic_eos_pinf", -1]),
]

SETTER_SCRIPT = r'''
import ctypes, json, sys
import petsc4py
petsc4py.init(sys.argv[:1])
from petsc4py import PETSc
lib = ctypes.CDLL(sys.argv[1])
comm = ctypes.c_void_p.in_dll(lib, "PETSC_COMM_WORLD")
lib.PetscErrorMessage.argtypes = [ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p]
out = {}
for name, setter, args in json.loads(sys.argv[2]):
    pic = ctypes.c_void_p()
    assert lib.PICCreate(comm, ctypes.byref(pic)) == 0
    conv = {"i": ctypes.c_int, "d": ctypes.c_double, "D": lambda v: (ctypes.c_double * len(v))(*v)}
    getattr(lib, setter).restype = ctypes.c_int
    code = getattr(lib, setter)(pic, *[conv[t](v) for t, v in args])
    text, specific = ctypes.c_char_p(), ctypes.c_char_p()
    assert code != 0 and lib.PetscErrorMessage(code, ctypes.byref(text), ctypes.byref(specific)) == 0
    out[name] = (specific.value or b"").decode()
    assert lib.PICDestroy(ctypes.byref(pic)) == 0
print("RESULT " + json.dumps(out))
'''


@pytest.fixture(scope="module")
def setter_messages(tmp_path_factory):
    """The message of each setter of SETTER_CASES called through the C API with its bad value."""
    import json
    import subprocess
    import sys
    from conftest import BUILD_DIR
    d = tmp_path_factory.mktemp("api")
    script = d / "setters.py"
    script.write_text(SETTER_SCRIPT)
    cases = json.dumps([c[:3] for c in SETTER_CASES])
    env, logdir = dict(os.environ, **MPI_ENV), None
    if SANITIZER:
        # the library of a sanitizer build in a Python process: its runtimes must be loaded first
        cc = os.environ.get("CC", "cc")
        env["LD_PRELOAD"] = " ".join(subprocess.run([cc, "-print-file-name=lib%s.so" % n], capture_output=True, text=True,
                                                    check=True).stdout.strip() for n in ("asan", "ubsan"))
        logdir = tempfile.mkdtemp(prefix="picgas-sanitizer-")
        sanitizer_env(env, logdir)
    cmd = [sys.executable, str(script), str(BUILD_DIR / "lib" / "libpicgas.so"), cases]
    p = subprocess.run(cmd, cwd=str(d), env=env, capture_output=True, text=True, timeout=TIMEOUT)
    if logdir:
        check_sanitizer_logs(logdir, cmd)
    assert p.returncode == 0, p.stdout + p.stderr
    return json.loads([ln for ln in p.stdout.splitlines() if ln.startswith("RESULT ")][0][7:])


# every row slow: the fixture (the library driven through ctypes) and the run take over a second
@pytest.mark.parametrize("name,args", slow_except_ids([(c[0], c[3]) for c in SETTER_CASES], keep_id=True))
def test_setter_and_option_give_the_same_message(tmp_path, setter_messages, name, args):
    res = run(SMALL + ["-pic_output", "out.h5"] + args, cwd=tmp_path, check=False, timeout=TIMEOUT)
    line = check_failed_cleanly(res, [args[-2]])  # the option of the value
    assert line == "picgas: error: " + setter_messages[name]
    assert listing(tmp_path) == []


def test_output_into_missing_directory(tmp_path):
    target = tmp_path / "no-such-dir" / "x.h5"
    res = run(SMALL + ["-pic_output", target], cwd=tmp_path, check=False, timeout=TIMEOUT)
    check_failed_cleanly(res, ["-pic_output", str(target), "No such file or directory"])
    assert not (tmp_path / "no-such-dir").exists()
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_output_into_missing_directory_on_2_ranks(tmp_path):
    target = tmp_path / "no-such-dir" / "x.h5"
    res = run(SMALL + ["-pic_output", target], ranks=2, cwd=tmp_path, check=False, timeout=TIMEOUT)
    check_failed_cleanly(res, ["-pic_output", str(target)])
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_existing_output_is_not_clobbered_by_a_failed_run(tmp_path):
    """A run that fails on bad input leaves an existing file of the requested name alone."""
    out = tmp_path / "out.h5"
    out.write_bytes(b"previous result")
    res = run(SMALL + ["-pic_cfl", 2, "-pic_output", out], cwd=tmp_path, check=False, timeout=TIMEOUT)
    check_failed_cleanly(res, ["-pic_cfl"])
    assert out.read_bytes() == b"previous result"
    assert not list(tmp_path.glob("*.tmp"))


def test_valid_small_run_succeeds(tmp_path):
    """The SMALL options used above are themselves valid (so each failure above is caused by the
    one bad option)."""
    res = run(SMALL + ["-pic_output", "out.h5"], cwd=tmp_path, timeout=TIMEOUT)
    assert res.returncode == 0 and res.summary["cells"] == 20
    assert (tmp_path / "out.h5").exists()


@pytest.mark.skipif(SANITIZER or VALGRIND, reason="AddressSanitizer and valgrind need more address space than the limit this test sets")
@pytest.mark.slow
@pytest.mark.parametrize("ranks", [1, 2])
def test_too_many_particles_for_the_memory_is_one_line(tmp_path, ranks):
    """Particles that do not fit the memory the process can get (here an address-space limit,
    ulimit -v) stop the set-up with one line that says how much is needed and how much there is,
    instead of the kernel's out-of-memory killer or an error deep inside DMSwarm."""
    import resource
    import subprocess
    limit = 3 << 30

    def lower():
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    env = dict(os.environ, **MPI_ENV)
    cmd = command(["-pic_da_grid_x", 1000, "-pic_ppc", 60000 * ranks, "-pic_output", "out.h5"], ranks=ranks)
    p = subprocess.run(cmd, cwd=tmp_path, env=env, stdin=subprocess.DEVNULL, capture_output=True, text=True,
                       timeout=TIMEOUT, preexec_fn=lower)
    line = check_failed_cleanly(Result(p.returncode, p.stdout, p.stderr, None), ["out of memory", "-pic_da_grid_x 1000", "GiB"])
    need = float(re.search(r"needs about ([0-9.e+]+) GiB", line).group(1))
    have = float(re.search(r"([0-9.e+]+) GiB is available", line).group(1))
    assert need > have and have < limit / 2**30, line
    assert listing(tmp_path) == []


# ---------------------------------------------------------------------------------------------
# A checkpoint of format 3 (before issue 15: no density_update, pressure_average, energy_exchange
# attributes; the individual scheme had exp, mass, mass by default) restarts with the rules it was
# written with, bit for bit. The format-3 file is made from a format-4 one written with those rules:
# the three attributes and their options removed, format_version 3, and both checksums redone
# (the attributes' checksum is a sum of one term per attribute, src/checkpoint.c).

def _mix_int(x):
    with np.errstate(over="ignore"):
        return int(_mix(np.uint64(x % 2 ** 64)))


def _checksum_string(s):
    golden = 0x9E3779B97F4A7C15
    return sum(_mix_int(c + golden * (i + 1)) for i, c in enumerate(s.encode())) % 2 ** 64


def _string_term(name, value):
    return _mix_int(_checksum_string(name) ^ _mix_int(_checksum_string(value) + 3))


def _int_term(name, value):
    return _mix_int(_checksum_string(name) ^ _mix_int(value + 1))


PAPER_RULES = ["-pic_density_update", "exp", "-pic_pressure_average", "mass", "-pic_energy_exchange", "mass"]


def _as_format_3(src, dst):
    shutil.copyfile(src, dst)
    with h5py.File(dst, "r+") as f:
        a = f.attrs
        total = int(a["attributes_checksum"].decode() if isinstance(a["attributes_checksum"], bytes)
                    else a["attributes_checksum"], 16)
        for name in ("density_update", "pressure_average", "energy_exchange"):
            v = a[name]
            total -= _string_term(name, v.decode() if isinstance(v, bytes) else str(v))
            del a[name]
        assert int(np.asarray(a["format_version"]).ravel()[0]) == 4
        total += _int_term("format_version", 3) - _int_term("format_version", 4)
        a["format_version"] = np.asarray(a["format_version"]).dtype.type(3)
        a["attributes_checksum"] = np.bytes_("%016x" % (total % 2 ** 64))
        opts = a["options"].decode() if isinstance(a["options"], bytes) else a["options"]
        for k in range(0, len(PAPER_RULES), 2):
            opts = opts.replace(" %s %s" % (PAPER_RULES[k], PAPER_RULES[k + 1]), "")
        assert "pic_density_update" not in opts and "pic_pressure_average" not in opts, opts
        a["options"] = np.bytes_(opts)
        a["options_checksum"] = np.bytes_("%016x" % _checksum_string(opts))


@pytest.mark.slow
def test_format_3_checkpoint_restarts_with_the_paper_rules(tmp_path):
    base = SMALL + ["-pic_scene", "sod", "-pic_scheme", "individual"] + PAPER_RULES
    run(base + ["-pic_output", "full.h5"], cwd=tmp_path, timeout=TIMEOUT)
    run(base + ["-pic_checkpoint_interval", 10, "-pic_checkpoint_file", "ck4.h5", "-pic_ts_max_steps", 15,
                "-pic_output", "part.h5"], cwd=tmp_path, timeout=TIMEOUT)
    _as_format_3(tmp_path / "ck4.h5", tmp_path / "ck3.h5")
    # the converted file is a valid format-3 checkpoint, and restarts without naming any rule
    res = run(["-pic_restart", "ck3.h5", "-pic_ts_max_steps", 100000, "-pic_output", "rest.h5"], cwd=tmp_path,
              timeout=TIMEOUT)
    assert res.summary["restart_step"] == 10
    with h5py.File(tmp_path / "full.h5", "r") as a, h5py.File(tmp_path / "rest.h5", "r") as b:
        for g in ("grid", "particles"):
            for k in a[g]:
                assert np.array_equal(a[g][k][()], b[g][k][()]), (g, k)
        assert [b.attrs[k].decode() if isinstance(b.attrs[k], bytes) else b.attrs[k]
                for k in ("density_update", "pressure_average", "energy_exchange")] == ["exp", "mass", "mass"]
    # a rule chosen now against what a format-3 file had is refused
    bad = run(["-pic_restart", "ck3.h5", "-pic_energy_exchange", "volume", "-pic_pressure_average", "volume",
               "-pic_output", "no.h5"], cwd=tmp_path, check=False, timeout=TIMEOUT)
    assert bad.returncode != 0 and "written with -pic_pressure_average mass" in bad.stderr, bad.stderr[-1000:]
    assert not (tmp_path / "no.h5").exists()


@pytest.mark.slow
def test_checkpoint_with_an_unknown_rule_names_the_valid_ones(tmp_path):
    """A checkpoint whose energy_exchange is no rule (its checksum made to match) is refused with
    the rules there are, and no output is written."""
    base = SMALL + ["-pic_scene", "sod", "-pic_scheme", "individual"]
    run(base + ["-pic_checkpoint_interval", 10, "-pic_checkpoint_file", "ck.h5", "-pic_ts_max_steps", 15,
                "-pic_output", "part.h5"], cwd=tmp_path, timeout=TIMEOUT)
    with h5py.File(tmp_path / "ck.h5", "r+") as f:
        a = f.attrs
        total = int(a["attributes_checksum"].decode() if isinstance(a["attributes_checksum"], bytes)
                    else a["attributes_checksum"], 16)
        old = a["energy_exchange"].decode() if isinstance(a["energy_exchange"], bytes) else str(a["energy_exchange"])
        assert old == "relax"
        total += _string_term("energy_exchange", "heat") - _string_term("energy_exchange", old)
        a["energy_exchange"] = np.bytes_("heat")
        a["attributes_checksum"] = np.bytes_("%016x" % (total % 2 ** 64))
    bad = run(["-pic_restart", "ck.h5", "-pic_output", "no.h5"], cwd=tmp_path, check=False, timeout=TIMEOUT)
    assert bad.returncode != 0 and "has energy_exchange 'heat', not one of mass, volume, relax" in bad.stderr, \
        bad.stderr[-1000:]
    assert not (tmp_path / "no.h5").exists()
