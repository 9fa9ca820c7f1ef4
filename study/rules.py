#!/usr/bin/python3
"""The individual scheme's rules compared on the blast wave (docs/method.md, "The individual
scheme's rules"): for each set of rules (density update, pressure average, energy exchange) the
L1 density error of the refined sweep (cells 50 * 2^(k-1) with 100 * 2^(k-1) particles per cell),
of 400 cells x 100 and x 3200 per cell, the pressure total variation in 0.3 < x < 0.55 and the
particle volume's consistency at 400 x 100, against the lagrange reference at 12800 cells.

    rules.py [--kmax K] [--interp linear|quadratic] [--out DIR] [--picgas PATH] [RULES ...]

RULES are names of RULESETS (default: all); --kmax 6 (default 5) adds the 1600 x 3200 runs, about
nine minutes each on one core. The runs are one rank each, one at a time; the outputs go to DIR
(default out/rules) and are removed after they are measured, but for the reference.
Run it with Debian's /usr/bin/python3 (numpy, h5py).
"""
import argparse
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "python"))
from picgas.io import read_output  # noqa: E402  (the picgas package of this source tree)

HERE = Path(__file__).resolve().parent
BUILD = Path(os.environ.get("PICGAS_BUILD_DIR", HERE.parent / "build"))
RULESETS = {
    "classic": ["-pic_scheme", "classic"],
    "paper": ["-pic_scheme", "individual", "-pic_density_update", "exp", "-pic_pressure_average", "mass",
              "-pic_energy_exchange", "mass"],
    "jacobian-mass-mass": ["-pic_scheme", "individual", "-pic_density_update", "jacobian", "-pic_pressure_average",
                           "mass", "-pic_energy_exchange", "mass"],
    "jacobian-volume-mass": ["-pic_scheme", "individual", "-pic_density_update", "jacobian", "-pic_pressure_average",
                             "volume", "-pic_energy_exchange", "mass"],
    "jacobian-volume-volume": ["-pic_scheme", "individual", "-pic_density_update", "jacobian", "-pic_pressure_average",
                               "volume", "-pic_energy_exchange", "volume"],
    "default": ["-pic_scheme", "individual", "-pic_density_update", "jacobian", "-pic_pressure_average", "volume",
                "-pic_energy_exchange", "relax"],
}
MPI_ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"}


def run(picgas, args, out):
    env = dict(os.environ, **MPI_ENV)
    p = subprocess.run([str(picgas)] + [str(a) for a in args] + ["-pic_output", str(out)], capture_output=True,
                       text=True, env=env)
    line = [ln for ln in p.stdout.splitlines() if ln.startswith("picgas:")]
    if p.returncode or not line:
        sys.exit("picgas failed: %s\n%s" % (" ".join(map(str, args)), p.stderr[-2000:]))
    return dict(re.findall(r"(\w+)=(\S+)", line[-1]))


def pressure_tv(h5):
    g = read_output(h5).grid
    x, p = g["x"], g["p"]
    sel = (x > 0.3) & (x < 0.55)
    return float(np.abs(np.diff(p[sel])).sum())


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("rules", nargs="*", choices=list(RULESETS) + [[]], default=[])
    ap.add_argument("--kmax", type=int, default=5)
    ap.add_argument("--interp", default="linear", choices=["linear", "quadratic"])
    ap.add_argument("--out", default=str(HERE.parent / "out" / "rules"))
    ap.add_argument("--picgas", default=str(BUILD / "bin" / "picgas"))
    a = ap.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    ref = out / "blastwave-lagrange-12800.h5"
    if not ref.exists():
        print("the reference: lagrange at 12800 cells (about 2.5 minutes)", flush=True)
        run(a.picgas, ["-pic_scene", "blastwave", "-pic_scheme", "lagrange", "-pic_da_grid_x", 12800, "-pic_cfl", 0.5], ref)
    sizes = [(50 * 2 ** (k - 1), 100 * 2 ** (k - 1)) for k in range(1, a.kmax + 1)] + [(400, 100), (400, 3200)]
    print("| rules | " + " | ".join("%dx%d" % s for s in sizes) + " | TV_p 400x100 | volume - 1 400x100 | orders |")
    print("|" + "---|" * (len(sizes) + 4))
    for name in a.rules or list(RULESETS):
        errs, tv, vol = {}, None, "-"
        for cells, ppc in sizes:
            h5 = out / ("%s-%d-%d.h5" % (name, cells, ppc))
            s = run(a.picgas, ["-pic_scene", "blastwave", "-pic_da_grid_x", cells, "-pic_ppc", ppc, "-pic_cfl", 0.5,
                               "-pic_interp", a.interp, "-pic_reference", ref] + RULESETS[name], h5)
            errs[(cells, ppc)] = float(s["l1_rho"])
            if (cells, ppc) == (400, 100):
                tv = pressure_tv(h5)
                vol = s.get("particle_volume_rel", "-")
            h5.unlink()
        ref_errs = [errs[s] for s in sizes[:a.kmax]]
        orders = ["%.2f" % np.log2(e0 / e1) for e0, e1 in zip(ref_errs, ref_errs[1:])]
        print("| %s | %s | %.1f | %s | %s |" % (name, " | ".join("%.4g" % errs[s] for s in sizes), tv, vol,
                                                 ", ".join(orders)), flush=True)


if __name__ == "__main__":
    main()
