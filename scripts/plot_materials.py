#!/usr/bin/python3
"""Profiles of runs with two materials, the cells coloured by the first material's mass fraction,
the exact solution (the output's /exact) in black: the figure of docs/materials.md, "Results at 400 cells".

    plot_materials.py OUT.h5 [OUT.h5 ...] [--labels a,b,...] [-o FIG.png] [--title TEXT]

Each file is a column (rows rho, u, p); the outputs must have /exact (a scene with an exact
solution and -pic_reference exact, the default).
"""
import argparse
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "study"))
sys.path.insert(0, str(HERE.parent / "python"))

import figures as F  # noqa: E402
from picgas.io import read_output  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("files", nargs="+", type=Path)
    ap.add_argument("--labels", default=None, help="column titles, comma-separated (default: the schemes)")
    ap.add_argument("-o", "--output", type=Path, default=Path("materials.png"))
    ap.add_argument("--title", default=None)
    a = ap.parse_args(argv)
    labels = a.labels.split(",") if a.labels else None
    if labels and len(labels) != len(a.files):
        ap.error("--labels names %d columns, %d files given" % (len(labels), len(a.files)))
    cols = []
    for i, f in enumerate(a.files):
        o = read_output(f)
        if "materials" not in o.attrs:
            ap.error("%s has no materials (a run with -pic_materials or a scene with materials)" % f)
        if not o.exact:
            ap.error("%s has no /exact: plot a scene with an exact solution" % f)
        names = o.attrs["materials"].split(",")
        cols.append((labels[i] if labels else o.attrs["scheme"], o.grid, o.exact,
                     (names[0], np.asarray(o.grid["mass_fraction_" + names[0]]).ravel())))
    o = read_output(a.files[0])
    title = a.title or "%s, %d cells x %d ppc, t = %g; black: the exact solution" % (o.attrs["scene"], o.attrs["cells"], o.attrs["ppc"], o.attrs["time"])
    F.material_profiles(a.output, cols, title)
    print("plot_materials: wrote %s" % a.output)


if __name__ == "__main__":
    main()
