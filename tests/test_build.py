"""Building off Debian (issue 17): cmake/picgasDependencies.cmake finds PETSc with PETSC_DIR and
PETSC_ARCH and HDF5 through PETSc's own configuration or FindHDF5, without pkg-config's search
path.

The project is configured (not built; -DBUILD_TESTING=OFF) in temporary directories with
PKG_CONFIG_LIBDIR set to an empty directory, which hides every system pkg-config module (Debian's
PETSc.pc and its hdf5-openmpi.pc), and PETSC_DIR/PETSC_ARCH pointing at the PETSc this build uses
(read from its CMakeCache.txt): configure must succeed and find the same PETSc, with HDF5 from
PETSc's petscvariables or, with -DPICGAS_HDF5_FROM=FINDHDF5, from CMake's FindHDF5. A PETSC_DIR
without a PETSc, and no PETSc at all, stop configure with a message that says so. Each configure
takes one to three seconds.
"""
import re
from pathlib import Path

import pytest

from conftest import BUILD_DIR, CMAKE, SOURCE_DIR, sh


def cache(build):
    """The entries of a CMakeCache.txt: {name: value}."""
    entries = {}
    for ln in (Path(build) / "CMakeCache.txt").read_text().splitlines():
        m = re.match(r"^([A-Za-z0-9_]+):[A-Z]+=(.*)$", ln)
        if m:
            entries[m.group(1)] = m.group(2)
    return entries


@pytest.fixture(scope="module")
def petsc():
    """(prefix, version) of the PETSc this build uses."""
    c = cache(BUILD_DIR)
    if "PICGAS_PETSC_PREFIX" not in c:
        pytest.skip("%s was configured before cmake/picgasDependencies.cmake" % BUILD_DIR)
    return Path(c["PICGAS_PETSC_PREFIX"]).resolve(), c["PICGAS_PETSC_VERSION"]


def configure(tmp_path, env, *args):
    """cmake -S SOURCE -B tmp/build with every system pkg-config module hidden (PKG_CONFIG_LIBDIR an
    empty directory, PKG_CONFIG_PATH empty) and only env's PETSC_DIR/PETSC_ARCH (the caller's
    environment's removed); the CompletedProcess, with .build the build directory."""
    empty = tmp_path / "no-pkgconfig"
    empty.mkdir()
    build = tmp_path / "build"
    cmd = ["env", "-u", "PETSC_DIR", "-u", "PETSC_ARCH", "PKG_CONFIG_LIBDIR=%s" % empty, "PKG_CONFIG_PATH="]
    cmd += ["%s=%s" % kv for kv in env.items()]
    cmd += [CMAKE, "-S", SOURCE_DIR, "-B", build, "-DBUILD_TESTING=OFF", "-DCMAKE_BUILD_TYPE=Release"] + list(args)
    p = sh(cmd, timeout=120)
    p.build = build
    return p


def layouts(prefix):
    """PETSC_DIR/PETSC_ARCH pairs that name the PETSc at prefix: the prefix itself (an installed
    PETSc, PETSC_ARCH empty) and its parent with the last component as PETSC_ARCH (PETSc's own
    build tree, $PETSC_DIR/$PETSC_ARCH)."""
    return {"prefix": {"PETSC_DIR": str(prefix), "PETSC_ARCH": ""},
            "dir+arch": {"PETSC_DIR": str(prefix.parent), "PETSC_ARCH": prefix.name}}


@pytest.mark.slow  # a cmake configure, over a second (quick: the other configure errors of this file)
@pytest.mark.parametrize("layout", ["prefix", "dir+arch"])
def test_petsc_dir_without_pkg_config_modules(petsc, layout, tmp_path):
    """PETSc from $PETSC_DIR/$PETSC_ARCH/lib/pkgconfig, HDF5 from PETSc's configuration: the same
    PETSc as the build's, though pkg-config's own search path has neither PETSc nor HDF5."""
    prefix, version = petsc
    p = configure(tmp_path, layouts(prefix)[layout])
    assert p.returncode == 0, p.stdout + p.stderr
    c = cache(p.build)
    assert Path(c["PICGAS_PETSC_PREFIX"]).resolve() == prefix and c["PICGAS_PETSC_VERSION"] == version, c
    assert Path(c["PICGAS_PETSC_PC_DIR"]).resolve() == (prefix / "lib" / "pkgconfig").resolve()
    assert c["PICGAS_HDF5_FOUND_BY"].startswith("PETSc's configuration"), c["PICGAS_HDF5_FOUND_BY"]
    assert "picgas: PETSc %s at %s" % (version, c["PICGAS_PETSC_PREFIX"]) in p.stdout
    assert c["PICGAS_HDF5_INCLUDE_DIRS"] == cache(BUILD_DIR)["PICGAS_HDF5_INCLUDE_DIRS"]


@pytest.mark.slow
def test_findhdf5_fallback(petsc, tmp_path):
    """-DPICGAS_HDF5_FROM=FINDHDF5: HDF5 from CMake's FindHDF5 (parallel preferred), with the same
    PETSc."""
    prefix, version = petsc
    p = configure(tmp_path, layouts(prefix)["prefix"], "-DPICGAS_HDF5_FROM=FINDHDF5")
    assert p.returncode == 0, p.stdout + p.stderr
    c = cache(p.build)
    assert Path(c["PICGAS_PETSC_PREFIX"]).resolve() == prefix
    assert c["PICGAS_HDF5_FOUND_BY"].startswith("FindHDF5"), c["PICGAS_HDF5_FOUND_BY"]
    assert "picgas: HDF5 from FindHDF5" in p.stdout


def test_petsc_dir_without_petsc(tmp_path):
    p = configure(tmp_path, {"PETSC_DIR": str(tmp_path / "nowhere"), "PETSC_ARCH": "arch-x"})
    assert p.returncode != 0
    err = re.sub(r"\s+", " ", p.stderr)
    assert "picgas: no PETSc at PETSC_DIR=%s PETSC_ARCH=arch-x" % (tmp_path / "nowhere") in err, p.stderr
    assert "lib/pkgconfig/PETSc.pc" in err


def test_no_petsc_at_all(tmp_path):
    p = configure(tmp_path, {})
    assert p.returncode != 0
    err = re.sub(r"\s+", " ", p.stderr)
    assert "picgas: PETSc >= 3.18 not found (pkg-config)" in err and "PETSC_DIR" in err, p.stderr


def test_bad_hdf5_source(petsc, tmp_path):
    p = configure(tmp_path, layouts(petsc[0])["prefix"], "-DPICGAS_HDF5_FROM=h5py")
    assert p.returncode != 0
    assert "PICGAS_HDF5_FROM=h5py: must be AUTO, PETSC or FINDHDF5" in p.stderr, p.stderr
