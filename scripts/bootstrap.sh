#!/usr/bin/env bash
# picgas bootstrap for a fresh Debian 12 machine: install the Debian packages that are missing,
# configure and build (Release), then either run the blast-wave example or the test suite.
#
#   bash scripts/bootstrap.sh run    # build, run the blast wave on 2 ranks, plot it into out/
#   bash scripts/bootstrap.sh test   # build, run the tests with ctest, then the bad-input corpus
#                                    # and the checkpoint tests again with an ASan/UBSan build
#
# In CI (the environment variable CI set, as CI services do, and not "false" or "0") the test mode
# first checks the format of the C sources (scripts/check-format.sh) and builds with -Werror.
#
# Works from any current directory. Runs as root, or as a user with sudo for the install step.
# Environment: BUILD_DIR (default build), SANITIZE_DIR (default build-asan), JOBS (default 2)
# override the build directories and the parallel build (and test) level.
set -euo pipefail

usage() {
  cat <<EOF
usage: bash scripts/bootstrap.sh run|test

  run   install missing Debian packages, build, run the blast wave on 2 MPI ranks
        (examples/blastwave.opts) into out/blastwave.h5 and plot it into out/blastwave.png
  test  install missing Debian packages, build, run the test suite (ctest), then the bad-input
        corpus and the checkpoint tests under AddressSanitizer and UBSan (a second build)
EOF
}

if [[ $# -ne 1 ]]; then
  usage >&2
  exit 2
fi
case "$1" in
  run | test) mode=$1 ;;
  -h | --help | help)
    usage
    exit 0
    ;;
  *)
    echo "bootstrap: unknown subcommand '$1'" >&2
    usage >&2
    exit 2
    ;;
esac

# Repository root, from this script's location.
cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT=$(pwd -P)
BUILD_DIR=${BUILD_DIR:-build}
SANITIZE_DIR=${SANITIZE_DIR:-build-asan}
JOBS=${JOBS:-2}
# Debian's interpreter: petsc4py, h5py and pytest are installed for it, not for e.g. a pyenv python3.
PYTHON=/usr/bin/python3

# CI: the format check before the build, warnings as errors
ci=0
[[ -n "${CI:-}" && "${CI}" != false && "${CI}" != 0 ]] && ci=1
NPHASES=4
[[ $mode == test ]] && NPHASES=$((5 + ci))
PHASE=0
phase() {
  PHASE=$((PHASE + 1))
  printf '\n==> [%d/%d] %s\n' "$PHASE" "$NPHASES" "$*"
}
die() {
  echo "bootstrap: error: $*" >&2
  exit 1
}
on_error() { echo "bootstrap: FAILED (exit status $1) running: $2" >&2; }
trap 'on_error $? "$BASH_COMMAND"' ERR

PACKAGES=(petsc-dev libhdf5-openmpi-dev python3-petsc4py python3-h5py-mpi python3-pytest
  python3-pytest-xdist python3-numpy python3-matplotlib openmpi-bin pkg-config cmake gcc make)
# the format check (scripts/check-format.sh); venv for the test tools from pip (below);
# ParaView's reader for the series' XDMF files (tests/test_series.py: pvpython, reading only)
[[ $mode == test ]] && PACKAGES+=(clang-format python3-venv python3-paraview)

# ---------------------------------------------------------------------------------------------
phase "Checking Debian packages"
command -v dpkg-query >/dev/null 2>&1 || die "dpkg-query not found: this script is for Debian 12"
if [[ -r /etc/os-release ]]; then
  # shellcheck disable=SC1091
  . /etc/os-release
  if [[ "${ID:-}" != debian || "${VERSION_ID:-}" != 12 ]]; then
    echo "bootstrap: warning: written for Debian 12, this is ${PRETTY_NAME:-unknown}; trying anyway" >&2
  fi
fi

missing=()
for p in "${PACKAGES[@]}"; do
  status=$(dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null || true)
  [[ "$status" == installed* ]] || missing+=("$p")
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "all ${#PACKAGES[@]} packages are installed"
else
  echo "missing: ${missing[*]}"
  if [[ $(id -u) -eq 0 ]]; then
    SUDO=()
  elif command -v sudo >/dev/null 2>&1; then
    SUDO=(sudo)
  else
    die "not root and no sudo: install as root: apt-get install ${missing[*]}"
  fi
  echo "running apt-get update"
  "${SUDO[@]}" apt-get update
  echo "installing ${missing[*]}"
  "${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${missing[@]}"
fi

# ---------------------------------------------------------------------------------------------
# Open MPI: allow running as root (containers, CI) and more ranks than cores (the tests run 3, 4
# and 8 ranks on small machines; timings are never taken oversubscribed, see bench/bench.py).
if [[ $(id -u) -eq 0 ]]; then
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
fi
export OMPI_MCA_rmaps_base_oversubscribe=1

if [[ $mode == test && $ci -eq 1 ]]; then
  phase "Format check (scripts/check-format.sh, .clang-format)"
  bash scripts/check-format.sh
fi

werror=()
[[ $ci -eq 1 ]] && werror=(-DPICGAS_WERROR=ON)
phase "Configuring (cmake, Release${werror:+, -Werror}) in $ROOT/$BUILD_DIR"
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release "${werror[@]}"

phase "Building"
cmake --build "$BUILD_DIR" -j"$JOBS"
[[ -x "$BUILD_DIR/bin/picgas" ]] || die "build finished but $BUILD_DIR/bin/picgas is missing"

# ---------------------------------------------------------------------------------------------
if [[ $mode == run ]]; then
  phase "Running the blast wave on 2 MPI ranks"
  mkdir -p out
  mpirun -n 2 "$BUILD_DIR/bin/picgas" -options_file examples/blastwave.opts -pic_output out/blastwave.h5
  [[ -s out/blastwave.h5 ]] || die "picgas did not write out/blastwave.h5"
  echo "plotting the profiles"
  "$PYTHON" scripts/plot_profiles.py out/blastwave.h5 -o out/blastwave.png --particles
  printf '\n==> Done\n'
  echo "  results (HDF5): $ROOT/out/blastwave.h5"
  echo "  profile plot:   $ROOT/out/blastwave.png"
  echo "  program:        $ROOT/$BUILD_DIR/bin/picgas (-help lists the options; examples/*.opts are the scenes)"
else
  # Test tools from pip, not dependencies of picgas: the openPMD project's validator of the series
  # files (tests/test_series.py), in a virtual environment of the build (Debian's numpy and h5py
  # through --system-site-packages). Pinned, so that a new release cannot change what passes.
  tools="$ROOT/$BUILD_DIR/test-tools"
  if [[ ! -x "$tools/bin/openPMD_check_h5" ]]; then
    echo "installing openPMD-validator into $tools (pip)"
    "$PYTHON" -m venv --system-site-packages "$tools"
    "$tools/bin/pip" install -q --disable-pip-version-check openPMD-validator==1.1.0.6
  fi
  export PICGAS_OPENPMD_CHECK="$tools/bin/openPMD_check_h5"
  phase "Running the tests (ctest)"
  # two test files at a time (JOBS): each runs small problems on 1-3 ranks, CI has 2 cores
  ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$JOBS"
  # Bad input and faults must not crash, and the checkpoint, file, signal, load-balancing and regrid/split/merge
  # code must not touch memory it does not own: those tests again, built with -fsanitize=address,undefined; any
  # report of either sanitizer fails the test that ran it (tests/conftest.py, PICGAS_SANITIZER).
  phase "Bad input, faults, checkpoints, balance and grids under AddressSanitizer + UBSan ($SANITIZE_DIR)"
  cmake -S . -B "$SANITIZE_DIR" -DCMAKE_BUILD_TYPE=Release -DPICGAS_SANITIZE=ON
  cmake --build "$SANITIZE_DIR" -j"$JOBS" --target picgas_cli
  xdist=()
  if "$PYTHON" -c "import xdist" 2>/dev/null; then xdist=(-n "$JOBS"); fi
  PICGAS_BUILD_DIR="$ROOT/$SANITIZE_DIR" PICGAS_SOURCE_DIR="$ROOT" PICGAS_SANITIZER=1 \
    "$PYTHON" -m pytest -q -p no:cacheprovider "${xdist[@]}" tests/test_errors.py tests/test_options_files.py tests/test_files.py \
    tests/test_signals.py tests/test_bounded.py tests/test_checkpoint.py tests/test_balance.py tests/test_grid.py
  printf '\n==> Done: all tests passed\n'
fi
