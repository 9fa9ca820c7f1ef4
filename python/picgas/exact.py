"""Exact solutions of picgas's built-in Riemann-type scenes, computed in Python (written
independently of the library's C solver, src/riemann.c, so that each checks the other): the
exact Riemann solver for the 1D Euler equations of an ideal gas (Toro, Riemann Solvers and
Numerical Methods for Fluid Dynamics, chapter 4), with vacuum on the right, its samples and its
exact cell averages, and the scenes' states.

    from picgas.exact import scene_solution
    sol, (xmin, xmax), t = scene_solution("sod")
    rho, u, p = sol.sample(x, t)                      # point values
    avg = sol.cell_average_density(xmin, xmax, 200, t)   # exact cell averages of the density
"""
import math

import numpy as np

# ---------------------------------------------------------------------------------------------
# Exact Riemann solver for the 1D Euler equations of an ideal gas (Toro, ch. 4), with vacuum on
# one side (the right side, as in the vacuum scene). Written independently of src/riemann.c.
# ---------------------------------------------------------------------------------------------

def _f_and_df(p, rho, pk, c, g):
    if p > pk:  # shock
        A = 2.0 / ((g + 1.0) * rho)
        B = (g - 1.0) / (g + 1.0) * pk
        s = math.sqrt(A / (p + B))
        return (p - pk) * s, s * (1.0 - 0.5 * (p - pk) / (p + B))
    # rarefaction
    pr = p / pk
    return (2.0 * c / (g - 1.0) * (pr ** ((g - 1.0) / (2.0 * g)) - 1.0),
            1.0 / (rho * c) * pr ** (-(g + 1.0) / (2.0 * g)))


def riemann_star(L, R, g):
    """(p*, u*) of the Riemann problem with states L, R = (rho, u, p), both non-vacuum."""
    rl, ul, pl = L
    rr, ur, pr = R
    cl, cr = math.sqrt(g * pl / rl), math.sqrt(g * pr / rr)
    assert 2.0 * (cl + cr) / (g - 1.0) > ur - ul, "vacuum generated"
    # two-rarefaction guess, then Newton
    z = (g - 1.0) / (2.0 * g)
    p = ((cl + cr - 0.5 * (g - 1.0) * (ur - ul)) / (cl / pl ** z + cr / pr ** z)) ** (1.0 / z)
    for _ in range(100):
        fl, dl = _f_and_df(p, rl, pl, cl, g)
        fr, dr = _f_and_df(p, rr, pr, cr, g)
        pnew = max(p - (fl + fr + ur - ul) / (dl + dr), 1e-14 * p)
        if abs(pnew - p) <= 1e-15 * (pnew + p):
            p = pnew
            break
        p = pnew
    fl, _ = _f_and_df(p, rl, pl, cl, g)
    fr, _ = _f_and_df(p, rr, pr, cr, g)
    return p, 0.5 * (ul + ur) + 0.5 * (fr - fl)


class RiemannSolution:
    """Exact self-similar solution; sample(x, t) -> (rho, u, p); breakpoints(t) -> the x of the
    wave fronts (where the solution or its derivative jumps)."""

    def __init__(self, L, R, x0, g):
        self.L, self.R, self.x0, self.g = tuple(map(float, L)), tuple(map(float, R)), float(x0), float(g)
        self.vacuum_right = self.R[0] == 0.0
        rl, ul, pl = self.L
        g = self.g
        self.cl = math.sqrt(g * pl / rl)
        if self.vacuum_right:
            return
        rr, ur, pr = self.R
        self.cr = math.sqrt(g * pr / rr)
        self.ps, self.us = riemann_star(self.L, self.R, g)

    def _left_wave(self, s):
        rl, ul, pl = self.L
        g, cl, ps, us = self.g, self.cl, self.ps, self.us
        if ps > pl:  # left shock
            sl = ul - cl * math.sqrt((g + 1.0) / (2.0 * g) * ps / pl + (g - 1.0) / (2.0 * g))
            if s <= sl:
                return self.L
            rs = rl * (ps / pl + (g - 1.0) / (g + 1.0)) / ((g - 1.0) / (g + 1.0) * ps / pl + 1.0)
            return (rs, us, ps)
        cs = cl * (ps / pl) ** ((g - 1.0) / (2.0 * g))
        if s <= ul - cl:
            return self.L
        if s >= us - cs:
            return (rl * (ps / pl) ** (1.0 / g), us, ps)
        return self._fan_left(s)

    def _fan_left(self, s):
        rl, ul, pl = self.L
        g, cl = self.g, self.cl
        c = 2.0 / (g + 1.0) * (cl + 0.5 * (g - 1.0) * (ul - s))
        return (rl * (c / cl) ** (2.0 / (g - 1.0)), 2.0 / (g + 1.0) * (cl + 0.5 * (g - 1.0) * ul + s),
                pl * (c / cl) ** (2.0 * g / (g - 1.0)))

    def _right_wave(self, s):
        rr, ur, pr = self.R
        g, cr, ps, us = self.g, self.cr, self.ps, self.us
        if ps > pr:  # right shock
            sr = ur + cr * math.sqrt((g + 1.0) / (2.0 * g) * ps / pr + (g - 1.0) / (2.0 * g))
            if s >= sr:
                return self.R
            rs = rr * (ps / pr + (g - 1.0) / (g + 1.0)) / ((g - 1.0) / (g + 1.0) * ps / pr + 1.0)
            return (rs, us, ps)
        cs = cr * (ps / pr) ** ((g - 1.0) / (2.0 * g))
        if s >= ur + cr:
            return self.R
        if s <= us + cs:
            return (rr * (ps / pr) ** (1.0 / g), us, ps)
        c = 2.0 / (g + 1.0) * (cr - 0.5 * (g - 1.0) * (ur - s))
        return (rr * (c / cr) ** (2.0 / (g - 1.0)), 2.0 / (g + 1.0) * (-cr + 0.5 * (g - 1.0) * ur + s),
                pr * (c / cr) ** (2.0 * g / (g - 1.0)))

    def sample_point(self, x, t):
        s = (x - self.x0) / t
        if self.vacuum_right:
            rl, ul, pl = self.L
            g, cl = self.g, self.cl
            if s <= ul - cl:
                return self.L
            if s >= ul + 2.0 * cl / (g - 1.0):
                return (0.0, 0.0, 0.0)
            return self._fan_left(s)
        return self._left_wave(s) if s <= self.us else self._right_wave(s)

    def sample(self, x, t):
        x = np.atleast_1d(np.asarray(x, dtype=float))
        out = np.array([self.sample_point(xi, t) for xi in x])
        return out[:, 0], out[:, 1], out[:, 2]

    def breakpoints(self, t):
        g = self.g
        rl, ul, pl = self.L
        cl = self.cl
        if self.vacuum_right:
            speeds = [ul - cl, ul + 2.0 * cl / (g - 1.0)]
        else:
            rr, ur, pr = self.R
            ps, us, cr = self.ps, self.us, self.cr
            speeds = [us]
            if ps > pl:
                speeds.append(ul - cl * math.sqrt((g + 1.0) / (2.0 * g) * ps / pl + (g - 1.0) / (2.0 * g)))
            else:
                speeds += [ul - cl, us - cl * (ps / pl) ** ((g - 1.0) / (2.0 * g))]
            if ps > pr:
                speeds.append(ur + cr * math.sqrt((g + 1.0) / (2.0 * g) * ps / pr + (g - 1.0) / (2.0 * g)))
            else:
                speeds += [ur + cr, us + cr * (ps / pr) ** ((g - 1.0) / (2.0 * g))]
        return sorted(self.x0 + s * t for s in speeds)

    def cell_average_density(self, xmin, xmax, ncells, t, order=8):
        """Exact average of the density over each of ncells equal cells of [xmin, xmax]: each cell
        is split at the wave fronts and each smooth piece integrated by Gauss-Legendre quadrature
        (exact for the constant states, converged to round-off in the fans)."""
        return self.average_density_over(np.linspace(xmin, xmax, ncells + 1), t, order)

    def average_density_over(self, edges, t, order=8):
        """Exact average of the density over each cell [edges[i], edges[i+1]] (any widths), as
        cell_average_density."""
        bps = self.breakpoints(t)
        gx, gw = np.polynomial.legendre.leggauss(order)
        avg = np.empty(edges.size - 1)
        for i in range(avg.size):
            a, b = edges[i], edges[i + 1]
            pts = [a] + [q for q in bps if a < q < b] + [b]
            total = 0.0
            for lo, hi in zip(pts[:-1], pts[1:]):
                xs = 0.5 * (hi - lo) * gx + 0.5 * (hi + lo)
                total += 0.5 * (hi - lo) * sum(w * self.sample_point(xq, t)[0] for xq, w in zip(xs, gw))
            avg[i] = total / (b - a)
        return avg


# scene: (left state, right state, x0, gamma, (xmin, xmax), final time), each state (rho, u, p)
SCENES = {
    "sod": ((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), 0.5, 1.4, (0.0, 1.0), 0.2),
    "vacuum": ((1.0, 0.0, 1.0), (0.0, 0.0, 0.0), 0.5, 1.4, (0.0, 1.0), 0.05),
    "toro1": ((1.0, 0.75, 1.0), (0.125, 0.0, 0.1), 0.3, 1.4, (0.0, 1.0), 0.2),
    "toro2": ((1.0, -2.0, 0.4), (1.0, 2.0, 0.4), 0.5, 1.4, (0.0, 1.0), 0.15),
    "toro3": ((1.0, 0.0, 1000.0), (1.0, 0.0, 0.01), 0.5, 1.4, (0.0, 1.0), 0.012),
    "toro4": ((5.99924, 19.5975, 460.894), (5.99242, -6.19633, 46.0950), 0.4, 1.4, (0.0, 1.0), 0.035),
    "toro5": ((1.0, -19.59745, 1000.0), (1.0, -19.59745, 0.01), 0.8, 1.4, (0.0, 1.0), 0.012),
    # p = (gamma - 1) rho e with e = 0.1 and 1e-7
    "leblanc": ((1.0, 0.0, 2.0 / 3.0 * 0.1), (1e-3, 0.0, 2.0 / 3.0 * 1e-3 * 1e-7), 3.0, 5.0 / 3.0, (0.0, 9.0), 6.0),
    # examples/mach1000.opts (the riemann scene)
    "mach1000": ((5.99997, 986.0123112, 1166666.5), (1.0, 0.0, 1.0), 0.2, 1.4, (0.0, 1.0), 4.2e-4),
}


def scene_solution(name):
    """(RiemannSolution, (xmin, xmax), final time) of a scene of SCENES (its defaults)."""
    L, R, x0, g, dom, t = SCENES[name]
    return RiemannSolution(L, R, x0, g), dom, t
