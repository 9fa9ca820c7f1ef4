/*
   The particle pass of one step (the particle method's stage after the Eulerian one): the
   floor sums, the fused loop over the particles (energy increment, normalisation, velocity,
   density, move, deposit), what leaves and enters through the open ends, the exchange with the
   neighbour ranks (migrate.c) and the re-sort when needed (sort.c). The deposits outside the
   fused loop are in deposit.c.
*/
#include "deposit.h"

/*
   The particle stage of one step, in a single pass over the particles: energy increment (17)
   with the normalisation (18) (or the volume and relax exchanges' keep_i e_k + dev_i/rho_k), new velocity,
   density factor (the cell's (25), or jac: 1/(1 + tau v'(x_k)) of the particle's own move), the
   move with the interpolated face velocity, and the deposit (19)-(22) of the moved particle for
   the next step (pvol: the particle volume m_k/rho_k for the volume average of the pressures).
   quad, indiv, jac, pvol, exvol (and vext, nonu, blend) are compile-time constants at each call
   site, so the compiler makes one loop without branches on them for each combination used
   (KernelOfDensity() instantiates jac only where v' varies along a cell).

   In 1D the particles keep their order (the move x -> x + tau U(x) is monotone under the CFL
   condition), and they are kept sorted by cell (PICParticlesSort() when migration has broken
   the order up), so consecutive particles come from one cell and land in one cell. The pass
   keeps two runs in registers:
   - the source run: the coefficients of the cell the particle is in (energy increment,
     normalisation, new velocity, density factor, face velocities). A particle whose
     s = (x - xmin)/h lies in [c, c+1) of the current source cell c uses them as they are;
     only a particle of another cell looks its cell up (the same floor and the same
     coefficients as a lookup per particle would give, so the arithmetic is unchanged);
   - the destination run: the deposit sums of consecutive particles that land in one owned
     interior cell, added to that cell's accumulators once per run instead of a chain of
     load-add-store on the same address per particle. A particle whose new s lies in the
     run's cell continues it with no further test (it cannot have left the domain or the
     rank); any other takes the full path: the ends of the domain, a neighbour rank, a new run.
   The counts of source and destination run changes are returned (out->nsrc, out->ndst): they
   tell when the particles need sorting again.
*/
/* What crosses an open end in the particle pass: particles to remove, their mass and energy;
   and how often the pass changed source cell and destination run */
typedef struct {
  PetscInt  n, overflow;
  PetscReal m[2], e[2];
  PetscInt  nsrc, ndst;
} PICLeaving;

/* Particles of a chunk: phase A computes the update of up to PIC_CHUNK particles at once (a loop
   without branches, vectorised), phase B commits and deposits them in order. A chunk is sized to
   the particles the source cell is expected to hold (the previous cell's count), at least
   PIC_CHUNK_MIN: phase A's results past the cell's last particle are thrown away, and at 10
   particles per cell full chunks of 128 made the pass three times as long. The chunk's length
   does not change any result (each particle's update is its own). */
#define PIC_CHUNK     128
#define PIC_CHUNK_MIN 4

/* The grid of the pass as the deposit sees it: constants of one call of ParticleKernel() */
typedef struct {
  const PetscReal *restrict xf;
  PetscReal xmin, xmax, hinv;
  PetscInt  N, gxs, gxm, lo, hi; /* [lo, hi): the owned cells, local index */
  PetscInt  flo, fhi;            /* [flo, fhi): the cells of the short path */
} PICPassGrid;

/* The destination run of the pass: its deposit sums (scalars after inlining), its cell cur
   (local index, -1: none) as a real curd with its faces [dxl, dxr) (an empty interval: no short
   path), the particles that move to a neighbour rank (nleave; -1 - k when particle k moved more
   than a cell), the count of run changes, and zhi: the accumulators of the local cells below zhi
   are cleared (the pass clears a cell's when a run first reaches it, and the rest at its end, so
   that the accumulators are not cleared in a pass of their own before it) */
typedef struct {
  PetscReal M, C, MU, MU2, ME, MP, Em;
  PetscReal curd, dxl, dxr;
  PetscInt  cur, nleave, ndst, zhi;
} PICDest;

/* Clears the accumulators (zero sums, the largest minimum) of the local cells [lo, hi) */
static PIC_ALWAYS_INLINE void AccClear(PetscInt lo, PetscInt hi, PetscReal *restrict A, PetscReal *restrict Em)
{
  for (PetscInt l = lo; l < hi; l++) {
    for (PetscInt q = 0; q < PIC_NA; q++) A[l * PIC_NA + q] = 0;
    Em[l] = PETSC_MAX_REAL;
  }
}

static PIC_ALWAYS_INLINE void DestFlush(const PICDest *d, PetscReal *restrict A, PetscReal *restrict Em)
{
  if (d->cur >= 0) {
    const PICRun r = {d->M, d->C, d->MU, d->MU2, d->ME, d->MP, d->Em};
    RunFlush(&r, A, Em, d->cur);
  }
}

/*
   The destination of a moved particle k (xn, with ek, uk, rk, mk; sn = (xn - xmin)/h on the
   uniform grid) and its deposit: the short path when it lands in the current run's cell, else
   the ends of the domain, a neighbour rank, a new run. A particle gone through an open end is
   not deposited. Returns PETSC_FALSE if the particle moved more than a cell (the pass ends).
*/
static PIC_ALWAYS_INLINE PetscBool Deposit(PIC pic, const PICPassGrid *g, PICDest *d, PICLeaving *out, PetscReal *restrict x, PetscInt k, PetscReal xn, PetscReal snabs, PetscReal mk, PetscReal uk, PetscReal ek, PetscReal rk, PetscReal *restrict A, PetscReal *restrict Em, const PetscBool indiv, const PetscBool nonu, const PetscBool pvol, const PetscBool exvol)
{
  const PetscReal sn = nonu ? 0.0 : snabs - d->curd;

  if (PetscUnlikely(nonu ? !(xn >= d->dxl && xn < d->dxr) : !(sn >= 0 && sn < 1))) {
    /* PICCellOf(xn, ...) from its (xn - xmin)/h, computed already */
    PetscInt ln = (nonu ? PICCellOfFacesNear(xn, g->xf, g->N, (PetscInt)d->curd) : PICCellOfScaled(snabs, g->N)) - g->gxs;
    if (PetscUnlikely(xn < g->xmin || xn > g->xmax)) {
      const PetscInt side = xn > g->xmax;
      if (pic->bc[side] == PIC_BC_WALL) {
        /* the face velocity vanishes at a wall, so this only catches round-off and the
           quadratic interpolant's overshoot */
        xn = side ? 2.0 * g->xmax - xn : 2.0 * g->xmin - xn;
        ln = (nonu ? PICCellOfFacesNear(xn, g->xf, g->N, (PetscInt)d->curd) : PICCellOf(xn, g->xmin, g->hinv, g->N)) - g->gxs;
      } else if (pic->bc[side] == PIC_BC_PERIODIC) {
        /* stored wrapped; deposited in the ghost cell beyond the end, which the periodic DMDA
           sums into the cell at the other end */
        ln = (side ? g->N : -1) - g->gxs;
        xn = side ? xn - (g->xmax - g->xmin) : xn + (g->xmax - g->xmin);
      } else { /* outflow, or an inflow end the gas leaves through: the particle is gone */
        x[k] = xn;
        out->m[side] += mk;
        out->e[side] += mk * (ek + 0.5 * uk * uk);
        if (out->n < PICMig(pic)->nremovedmax) PICMig(pic)->removed[out->n] = k;
        else out->overflow = 1;
        out->n++;
        return PETSC_TRUE;
      }
    }
    if (PetscUnlikely(ln < g->lo || ln >= g->hi)) { /* to a neighbour rank */
      if (d->nleave < PICMig(pic)->nleaversmax) PICMig(pic)->leavers[d->nleave] = k;
      d->nleave++;
    }
    if (ln != d->cur) {
      /* a particle may cross at most one face per step (CFL < 1); the ghost layer is one cell */
      if (PetscUnlikely(ln < 0 || ln >= g->gxm)) {
        d->nleave = -1 - k;
        return PETSC_FALSE;
      }
      DestFlush(d, A, Em);
      if (ln >= d->zhi) { /* the first run in this cell (and any cells before it) */
        if (PetscUnlikely(ln > d->zhi)) AccClear(d->zhi, ln, A, Em);
        AccClear(ln, ln + 1, A, Em);
        d->zhi = ln + 1;
      }
      d->M = d->C = d->MU = d->MU2 = d->ME = d->MP = 0;
      d->Em                                        = PETSC_MAX_REAL;
      d->cur                                       = ln;
      if (ln >= g->flo && ln < g->fhi) {
        d->curd = (PetscReal)(ln + g->gxs);
        if (nonu) {
          d->dxl = g->xf[ln + g->gxs];
          d->dxr = g->xf[ln + g->gxs + 1];
        }
      } else {
        d->curd = -PETSC_MAX_REAL;
        d->dxl  = PETSC_MAX_REAL;
        d->dxr  = -PETSC_MAX_REAL;
      }
      d->ndst++;
    }
  }
  x[k] = xn;
  {
    const PetscReal t = d->M + mk; /* Fast2Sum: the run's sum is never smaller than one mass */
    d->C += (d->M - t) + mk;
    d->M = t;
  }
  d->MU += mk * uk;
  d->MU2 += mk * uk * uk;
  d->ME += mk * ek;
  if (indiv) d->MP += pvol ? mk / rk : mk * rk * ek; /* the volume average's sum V_k, or sum m rho_k e_k */
  d->Em = PetscMin(d->Em, exvol ? rk * ek : ek);     /* the volume exchange's floor test needs min rho_k e_k */
  return PETSC_TRUE;
}

/* The interpolated face velocity at xi in the source cell: linear; the uniform grid's
   quadratic with the centre term sq/4; the non-uniform grid's with sq = 4 (v(m) - (fl + fr)/2)
   from the weights of grid.c */
#define PIC_VELOCITY(XI, FL, DF, Q) (!quad ? (FL) + (DF) * (XI) : (nonu ? (FL) + (DF) * (XI) + (XI) * (1.0 - (XI)) * (Q) : (FL) + (DF) * (XI) + 0.25 * (XI) * (1.0 - (XI)) * (Q)))
/* Its derivative dv/dx at xi (the jacobian density update; jac implies quad or vext): a
   registered kernel's own (dvext[K]), else the quadratic's, d/dxi times 1/h_c */
#define PIC_DVDX(XI, DF, Q, SHI, K) (dvext ? dvext[K] : (nonu ? (SHI) * ((DF) + (1.0 - 2.0 * (XI)) * (Q)) : hinv * ((DF) + 0.25 * (1.0 - 2.0 * (XI)) * (Q))))

/* The source cell of the pass: the cell (as a real; a huge negative value: none) and, on a
   non-uniform grid, its faces [sxl, sxr) (an empty interval: none) and inverse width; its
   coefficients and the face terms of the interpolation */
typedef struct {
  PetscReal cd, sxl, sxr, shi;
  PetscReal de, dev, keep, a, b, u1, rho, fl, df, q;
  PetscReal al, ui; /* the velocity blend's alpha_i and u_i (blend) */
} PICSrc;

/* Looks up the source cell of a particle at xk (sorted particles: the next source cell is
   usually the one after the last), with the face terms formed as the lookup would form them */
static PIC_ALWAYS_INLINE void SourceCell(PIC pic, const PICPassGrid *g, PICSrc *sc, PetscReal xk, const PetscBool quad, const PetscBool nonu, const PetscBool blend)
{
  const PICCoef *restrict cf   = pic->kern.coef;
  const PetscReal *restrict qw = pic->qw;
  const PetscInt c = nonu ? PICCellOfFacesNear(xk, g->xf, g->N, sc->cd >= 0 ? (PetscInt)sc->cd + 1 : 0) : PICCellOf(xk, g->xmin, g->hinv, g->N), l = c - g->gxs;

  sc->cd = (PetscReal)c;
  if (nonu) {
    sc->sxl = g->xf[c];
    sc->sxr = g->xf[c + 1];
    sc->shi = pic->hiw[c];
  }
  sc->de   = cf[l].de;
  sc->dev  = cf[l].dev;
  sc->keep = cf[l].keep;
  sc->a    = cf[l].a;
  sc->b    = cf[l].b;
  sc->u1   = cf[l].u1;
  sc->rho  = cf[l].rho;
  sc->fl   = cf[l - 1].face;
  sc->df   = cf[l].face - cf[l - 1].face;
  /* In each cell the parabola through its two faces and, at its centre, the mean of the two
     three-face parabolas (c-3/2, c-1/2, c+1/2 and c-1/2, c+1/2, c+3/2) there. The literal
     "three nearest faces" switches parabola at the cell centre and jumps there by a third
     difference of the face velocities, O(jump) at a shock: particles then pile up at the
     centres of shocked cells and the time step collapses on fine grids. This one is
     continuous, interpolates the faces and is exact for quadratics. */
  if (quad && !nonu) sc->q = cf[l - 1].face + cf[l].face - cf[l - 2].face - cf[l + 1].face;
  if (quad && nonu) sc->q = qw[4 * c] * cf[l - 2].face + qw[4 * c + 1] * cf[l - 1].face + qw[4 * c + 2] * cf[l].face + qw[4 * c + 3] * cf[l + 1].face;
  if (blend) {
    const PetscReal *restrict bl = PICGetParticleMethod(pic)->blend;
    sc->al                       = bl[2 * l];
    sc->ui                       = bl[2 * l + 1];
  }
}

/*
   nonu: a non-uniform grid. A particle is then in the cell whose faces enclose it, tested by
   comparison with the two faces (the same test as PICCellOfFaces(), so that every part of the
   code puts it in the same cell), and xi = (x - x_{c-1/2})/h_c. On the uniform grid the cell
   is floor((x - xmin)/h) and xi its fraction, as before.

   blend: the particle method's velocity blend (PICParticleMethod velocityblend, a plug-in's
   FLIP/PIC): the new particle velocity is u1_i + alpha_i (u_k - u_i), from the particle's own
   u_k, instead of u1_i. A separate instantiation: the built-in schemes' loops do not change.
*/
static PIC_ALWAYS_INLINE PetscInt ParticleKernel(PIC pic, PetscReal tau, PetscInt n, PICFields *f, PetscReal *restrict A, PetscReal *restrict Em, PICLeaving *out, const PetscBool quad, const PetscBool indiv, const PetscReal *restrict vext, const PetscBool nonu, const PetscBool blend, const PetscBool jac, const PetscBool pvol, const PetscBool exvol)
{
  const PetscReal *restrict dvext = vext ? PICGetParticleMethod(pic)->dvbuf : NULL;
  PetscReal *restrict x = f->x, *restrict u = f->u, *restrict e = f->e, *restrict rho = f->rho;
  const PetscReal *restrict m  = f->m;
  const PetscReal *restrict xf = pic->xf;
  const PetscReal xmin = pic->xmin, hinv = 1.0 / pic->h;
  const PetscInt  gxs = pic->gxs, N = pic->cells, lo = pic->xs - gxs, hi = pic->xs + pic->xm - gxs;
  /* a destination run may take the short path if its cell is owned and not at an end of the
     domain: then a particle that lands in it has neither left the domain nor the rank */
  const PICPassGrid g    = {xf, xmin, pic->xmax, hinv, N, gxs, pic->gxm, lo, hi, PetscMax(lo, 1 - gxs), PetscMin(hi, N - 1 - gxs)};
  PetscInt          nsrc = 0, k = 0;
  PetscInt          ncur = 0, nprev = PIC_CHUNK; /* particles done in this source cell, and in the one before */
  /* the destination run and the source cell (local structs: their members become registers
     after inlining) */
  PICDest d  = {0, 0, 0, 0, 0, 0, PETSC_MAX_REAL, -PETSC_MAX_REAL, PETSC_MAX_REAL, -PETSC_MAX_REAL, -1, 0, 0, 0};
  PICSrc  sc = {-PETSC_MAX_REAL, PETSC_MAX_REAL, -PETSC_MAX_REAL, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  /* phase A's results: in the source cell (1) or not (0), new position, energy, density,
     velocity (blend) */
  PetscReal tok[PIC_CHUNK], txn[PIC_CHUNK], tsn[PIC_CHUNK], tek[PIC_CHUNK], trk[PIC_CHUNK], tuk[PIC_CHUNK];

  while (k < n) {
    const PetscReal s  = nonu ? 0.0 : (x[k] - xmin) * hinv;
    PetscReal       xi = nonu ? (x[k] - sc.sxl) * sc.shi : s - sc.cd;
    PetscInt        len, j;
    if (PetscUnlikely(nonu ? !(x[k] >= sc.sxl && x[k] < sc.sxr) : !(xi >= 0 && xi < 1))) {
      /* another source cell: s - c is exact for s in [c, c+1), so a particle of the current
         cell gets the xi that the lookup would give */
      SourceCell(pic, &g, &sc, x[k], quad, nonu, blend);
      xi = nonu ? (x[k] - sc.sxl) * sc.shi : s - sc.cd;
      nsrc++;
      if (ncur) nprev = ncur;
      ncur = 0;
      if (PetscUnlikely(nonu ? !(x[k] >= sc.sxl && x[k] < sc.sxr) : !(xi >= 0 && xi < 1))) {
        /* a particle at the right end of the last cell (s = N, xi = 1): on its own */
        const PetscReal mk = m[k], ek = PetscMax(exvol ? e[k] * sc.keep + sc.dev / rho[k] : e[k] + sc.de, 0.0) * sc.a + sc.b, uk = blend ? sc.u1 + sc.al * (u[k] - sc.ui) : sc.u1;
        PetscReal       rk = 0, v, xn;
        if (vext) v = vext[k];
        else v = PIC_VELOCITY(xi, sc.fl, sc.df, sc.q);
        xn   = x[k] + tau * v;
        u[k] = uk;
        e[k] = ek;
        if (indiv) rho[k] = rk = jac ? rho[k] / (1.0 + tau * PIC_DVDX(xi, sc.df, sc.q, sc.shi, k)) : rho[k] * sc.rho;
        if (!Deposit(pic, &g, &d, out, x, k, xn, (xn - xmin) * hinv, mk, uk, ek, rk, A, Em, indiv, nonu, pvol, exvol)) goto done;
        k++;
        continue;
      }
    }
    /* phase A: the chunk from k computed as if all its particles were in this source cell */
    /* as many as the cell should still hold (as the one before), else twice as many as it has;
       rounded up to a multiple of 4 (PIC_CHUNK and PIC_CHUNK_MIN are), so that the vector loop
       has no remainder (a particle past the cell costs less than a scalar remainder) */
    len                = (PetscMin(PIC_CHUNK, PetscMax(PIC_CHUNK_MIN, ncur < nprev ? nprev - ncur : ncur)) + 3) & ~(PetscInt)3;
    const PetscReal cd = sc.cd, sxl = sc.sxl, sxr = sc.sxr, shi = sc.shi;
    const PetscReal sde = sc.de, sdev = sc.dev, skeep = sc.keep, sa = sc.a, sb = sc.b, su1 = sc.u1, srho = sc.rho, sfl = sc.fl, sdf = sc.df, sq = sc.q, sal = sc.al, sui = sc.ui;
    PetscReal       in = 0; /* how many are in this cell: a sum of ones and zeros, exact in any order */
#define PIC_PHASE_A(J) \
  do { \
    const PetscReal xk = x[k + (J)]; \
    const PetscReal xj = nonu ? (xk - sxl) * shi : (xk - xmin) * hinv - cd; \
    PetscReal       v; \
    if (nonu) tok[J] = (xk >= sxl && xk < sxr) ? 1.0 : 0.0; \
    else tok[J] = (xj >= 0 && xj < 1) ? 1.0 : 0.0; \
    in += tok[J]; \
    tek[J] = PetscMax(exvol ? e[k + (J)] * skeep + sdev / rho[k + (J)] : e[k + (J)] + sde, 0.0) * sa + sb; \
    if (indiv) trk[J] = jac ? rho[k + (J)] / (1.0 + tau * PIC_DVDX(xj, sdf, sq, shi, k + (J))) : rho[k + (J)] * srho; \
    if (blend) tuk[J] = su1 + sal * (u[k + (J)] - sui); \
    if (vext) v = vext[k + (J)]; /* a registered whole-pass kernel filled them before the pass */ \
    else v = PIC_VELOCITY(xj, sfl, sdf, sq); \
    txn[J] = xk + tau * v; \
    if (!nonu) tsn[J] = (txn[J] - xmin) * hinv; \
  } while (0)
    if (PetscLikely(len <= n - k)) {
      const PetscInt nb = len >> 2;
#pragma omp simd reduction(+ \
                           : in)
      for (j = 0; j < 4 * nb; j++) PIC_PHASE_A(j);
    } else {
      len = n - k; /* the last particles */
#pragma omp simd reduction(+ \
                           : in)
      for (j = 0; j < len; j++) PIC_PHASE_A(j);
    }
#undef PIC_PHASE_A
    /* phase B: in order, the particles of this source cell: the whole chunk (the usual case)
       or up to the first particle of another cell (the first is of this one). If the last
       particle of the cell in the chunk is the in-th, the in are the first in and the next is of
       another cell (the usual case: the chunk ran past the cell's end); else it is looked for */
    {
      PetscInt mm = len, k0 = k;
      if (in != len) {
        while (tok[mm - 1] == 0) mm--; /* tok[0] is 1 */
        if (mm != (PetscInt)in)
          for (mm = 1; mm < len && tok[mm] != 0;) mm++;
      }
      for (j = 0; j < mm; j++) {
        const PetscReal mk = m[k0 + j], ek = tek[j], uk = blend ? tuk[j] : su1, rk = indiv ? trk[j] : 0;
        PetscReal       xn = txn[j];
        k                  = k0 + j;
        u[k]               = uk;
        e[k]               = ek;
        if (indiv) rho[k] = rk;
        if (!Deposit(pic, &g, &d, out, x, k, xn, nonu ? 0.0 : tsn[j], mk, uk, ek, rk, A, Em, indiv, nonu, pvol, exvol)) goto done;
      }
      k = k0 + mm;
      ncur += mm;
    }
  }
done:
  DestFlush(&d, A, Em);
  AccClear(d.zhi, g.gxm, A, Em);
  out->nsrc = nsrc;
  out->ndst = d.ndst;
  return d.nleave;
}
#undef PIC_VELOCITY
#undef PIC_DVDX

/*
   The velocities of a registered whole-pass kernel for the n local particles at x (and, for
   -pic_density_update jacobian, their derivatives) into the method's vbuf (dvbuf), from this
   step's move faces: called by PICEulerStage() once the faces are known, so that a density
   factor 1/(1 + tau v') that is not positive fails the step before anything has changed (the
   first such particle's cell in *bad, else -1), and by the particle stage if the scheme's
   trystep did not.
*/
PetscErrorCode PICParticlesExternalVelocities(PIC pic, PetscReal tau, PetscInt *bad)
{
  PICParticleMethod *pm  = PICGetParticleMethod(pic);
  const PetscBool    jac = (PetscBool)(pm->individual && pic->dupd.kind == PIC_DUPD_JACOBIAN);
  PICFields          f;
  PetscInt           n;

  PetscFunctionBegin;
  *bad = -1;
  PetscCall(DMSwarmGetLocalSize(pic->sw, &n));
  for (PetscInt l = -1; l < pic->gxm; l++) pic->kern.faces[l + 1] = pic->kern.coef[l].face;
  if (n > pm->nvbuf) {
    PetscCall(PetscFree(pm->vbuf));
    PetscCall(PetscFree(pm->dvbuf));
    pm->nvbuf = PetscMax(n + n / 10, 2 * pm->nvbuf);
    PetscCall(PetscMalloc1(pm->nvbuf, &pm->vbuf));
  }
  if (jac && !pm->dvbuf) PetscCall(PetscMalloc1(pm->nvbuf, &pm->dvbuf));
  PetscCall(PICParticlesGetFields(pic, &f));
  if (n) PetscCall((*pic->interp.fn)(pic, n, f.x, pm->vbuf, pic->interp.ctx));
  if (n && jac) {
    PetscCall((*pic->interp.dfn)(pic, n, f.x, pm->dvbuf, pic->interp.ctx));
    for (PetscInt k = 0; k < n; k++) {
      const PetscReal d = 1.0 + tau * pm->dvbuf[k];
      if (PetscUnlikely(!(d > 0) || !PICIsFinite(d))) {
        *bad = PICCellOfGrid(pic, f.x[k]);
        break;
      }
    }
  }
  PetscCall(PICParticlesRestoreFields(pic, &f));
  pm->vready = PETSC_TRUE;
  PetscFunctionReturn(0);
}

/* The instantiation of the pass for the particle densities: none (classic); with them, the
   density factor of the cell or of the particle's own move (jac: the jacobian update where the
   velocity's derivative varies along the cell, quadratic or registered kernels; with linear
   interpolation the cell's factor is the same), and by rules (a constant of the entry point):
   0 the mass average of the pressures and the mass exchange, 1 the volume average (pvol), 2 the
   volume average and the volume or relax exchange (exvol) */
static PIC_ALWAYS_INLINE PetscInt KernelOfDensity(PIC pic, PetscReal tau, PetscInt n, PICFields *f, PetscReal *A, PetscReal *Em, PICLeaving *out, const PetscBool quad, const PetscReal *vext, const PetscBool nonu, const PetscBool blend, const int rules)
{
  const PetscBool jac = (PetscBool)((quad || vext) && pic->dupd.kind == PIC_DUPD_JACOBIAN), pvol = (PetscBool)(rules >= 1), exvol = (PetscBool)(rules == 2);

  if (!rules && !f->rho) return ParticleKernel(pic, tau, n, f, A, Em, out, quad, PETSC_FALSE, vext, nonu, blend, PETSC_FALSE, PETSC_FALSE, PETSC_FALSE);
  if (jac) return ParticleKernel(pic, tau, n, f, A, Em, out, quad, PETSC_TRUE, vext, nonu, blend, PETSC_TRUE, pvol, exvol);
  return ParticleKernel(pic, tau, n, f, A, Em, out, quad, PETSC_TRUE, vext, nonu, blend, PETSC_FALSE, pvol, exvol);
}

/* The instantiation of the pass for the scheme: with or without the method's velocity blend (a
   plug-in's; the built-in schemes have none), then for its particle densities */
static PIC_ALWAYS_INLINE PetscInt KernelOfScheme(PIC pic, PetscReal tau, PetscInt n, PICFields *f, PetscReal *A, PetscReal *Em, PICLeaving *out, const PetscBool quad, const PetscReal *vext, const PetscBool nonu, const int rules)
{
  if (PetscUnlikely(PICGetParticleMethod(pic)->velocityblend)) return KernelOfDensity(pic, tau, n, f, A, Em, out, quad, vext, nonu, PETSC_TRUE, rules);
  return KernelOfDensity(pic, tau, n, f, A, Em, out, quad, vext, nonu, PETSC_FALSE, rules);
}

/* The instantiation of the particle pass for the interpolation and scheme (a registered kernel's
   velocities are in the method's vbuf already), on a uniform or a non-uniform grid (nonu constant) */
static PIC_ALWAYS_INLINE PetscInt KernelOfGrid(PIC pic, PetscReal tau, PetscInt n, PICFields *f, PetscReal *A, PetscReal *Em, PICLeaving *out, const PetscBool nonu, const int rules)
{
  if (pic->interp.kind == PIC_KERNEL_LINEAR) return KernelOfScheme(pic, tau, n, f, A, Em, out, PETSC_FALSE, NULL, nonu, rules);
  if (pic->interp.kind == PIC_KERNEL_QUADRATIC) return KernelOfScheme(pic, tau, n, f, A, Em, out, PETSC_TRUE, NULL, nonu, rules);
  return KernelOfScheme(pic, tau, n, f, A, Em, out, PETSC_FALSE, PICGetParticleMethod(pic)->vbuf, nonu, rules);
}

/*
   The particle pass compiled twice (CMake option PICGAS_AVX2): for the baseline instruction set
   of the compiler's target (x86-64: SSE2), as the whole library is, and on x86-64 for AVX2 as well
   (three-operand instructions, 4-wide vectors: about 20 % more particle throughput). One copy is
   chosen once per process, at set-up (PICParticlePassISA()): AVX2 where the processor and the
   operating system support it, so that a library built anywhere runs on any processor of its
   architecture at the speed of the one it runs on. The library is compiled with
   -ffp-contract=off (AVX2 has no fused multiply-add, and no a * b + c is contracted into one), so
   the two copies give the same results bit for bit; the environment variable PICGAS_ISA=baseline
   forces the baseline copy to show it.
*/
typedef PetscInt (*PICPassFn)(PIC, PetscReal, PetscInt, PICFields *, PetscReal *, PetscReal *, PICLeaving *);

/* One entry point per ISA and set of rules (0: mass, 1: volume average, 2: volume average and
   volume or relax exchange), each a function of its own: with every instantiation inlined into one function GCC
   optimised the loops worse (callgrind: 20 % more instructions in the particle pass of the
   classic and the paper's schemes when the rules' instantiations were added to them) */
#define PIC_PASS_ENTRY(NAME, ATTR, RULES) \
  ATTR static PetscInt NAME(PIC pic, PetscReal tau, PetscInt n, PICFields *f, PetscReal *A, PetscReal *Em, PICLeaving *out) \
  { \
    return pic->uniform ? KernelOfGrid(pic, tau, n, f, A, Em, out, PETSC_FALSE, RULES) : KernelOfGrid(pic, tau, n, f, A, Em, out, PETSC_TRUE, RULES); \
  }
PIC_PASS_ENTRY(PassBaseline0, , 0)
PIC_PASS_ENTRY(PassBaseline1, , 1)
PIC_PASS_ENTRY(PassBaseline2, , 2)
static const PICPassFn PassBaseline[3] = {PassBaseline0, PassBaseline1, PassBaseline2};

#if defined(PICGAS_AVX2_CLONE)
PIC_PASS_ENTRY(PassAVX20, __attribute__((target("avx2"))), 0)
PIC_PASS_ENTRY(PassAVX21, __attribute__((target("avx2"))), 1)
PIC_PASS_ENTRY(PassAVX22, __attribute__((target("avx2"))), 2)
static const PICPassFn PassAVX2[3] = {PassAVX20, PassAVX21, PassAVX22};
#endif
#undef PIC_PASS_ENTRY

static const PICPassFn *PassOfISA = NULL; /* the chosen copies; NULL: not chosen yet */
static const char      *PassISA   = NULL; /* its name */

/*
   The instruction set of the particle pass, "avx2" or "baseline" (isa may be NULL), chosen on the
   first call in the process. The environment variable PICGAS_ISA: unset, empty or "auto": AVX2
   if this build has the AVX2 copy and the processor supports it, else the baseline; "baseline":
   the baseline copy; "avx2": the AVX2 copy, an error where the build or the processor has none.
*/
PetscErrorCode PICParticlePassISA(PIC pic, const char **isa)
{
  PetscFunctionBegin;
  if (!PassOfISA) {
    const char *env   = getenv("PICGAS_ISA");
    PetscBool   built = PETSC_FALSE, avx2 = PETSC_FALSE;
#if defined(PICGAS_AVX2_CLONE)
    built = PETSC_TRUE;
    __builtin_cpu_init();
    avx2 = __builtin_cpu_supports("avx2") ? PETSC_TRUE : PETSC_FALSE;
#endif
    if (env && env[0] && strcmp(env, "auto")) {
      PetscCheck(!strcmp(env, "baseline") || !strcmp(env, "avx2"), PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_WRONG, "environment variable PICGAS_ISA=%s: not an instruction set of the particle pass; allowed: auto, avx2, baseline", env);
      PetscCheck(!strcmp(env, "baseline") || avx2, PetscObjectComm((PetscObject)pic), PETSC_ERR_SUP_SYS, "environment variable PICGAS_ISA=avx2: %s; allowed here: auto, baseline", built ? "this processor has no AVX2" : "this build has no AVX2 copy of the particle pass (built with PICGAS_AVX2=OFF, or not for x86-64)");
      if (!strcmp(env, "baseline")) avx2 = PETSC_FALSE;
    }
#if defined(PICGAS_AVX2_CLONE)
    PassOfISA = avx2 ? PassAVX2 : PassBaseline;
#else
    PassOfISA = PassBaseline;
#endif
    PassISA = avx2 ? "avx2" : "baseline";
  }
  if (isa) *isa = PassISA;
  PetscFunctionReturn(0);
}

/* (18) needs the sum of the floored particle energies of a cell. Where no particle of a cell can
   go negative (the cell's lowest particle energy plus the increment is >= 0) that sum is known
   from the deposit; only if some cell needs the floor is there a pass over the particles to sum
   it, which finishes the flagged cells' coefficients. */
static PetscErrorCode FloorPass(PIC pic, PetscInt n, const PICFields *pf)
{
  const PetscInt  gxs   = pic->gxs;
  PetscInt        nflag = 0;
  PICFields       f     = *pf;
  const PetscBool byvol = (PetscBool)(f.rho && PICExchangeByVolume(pic));

  PetscFunctionBegin;
  for (PetscInt i = pic->xs; i < pic->xs + pic->xm; i++) nflag += pic->kern.cflag[i - gxs];
  if (nflag) {
    const PetscReal *sg;
    for (PetscInt k = 0, g = 0; k < n; k++) {
      const PetscInt l = (g = PICCellOfGridNear(pic, f.x[k], g)) - gxs;
      if (pic->kern.cflag[l]) pic->kern.cs[l] += f.m[k] * PetscMax(byvol ? f.e[k] * pic->kern.coef[l].keep + pic->kern.coef[l].dev / f.rho[k] : f.e[k] + pic->kern.coef[l].de, 0.0);
    }
    PetscCall(VecGetArrayRead(pic->state, &sg));
    for (PetscInt i = pic->xs; i < pic->xs + pic->xm; i++) {
      const PetscInt l = i - gxs;
      if (!pic->kern.cflag[l]) continue;
      {
        const PetscReal e1 = pic->kern.coef[l].b, Q = sg[(i - pic->xs) * PIC_NF + PIC_F_M] * e1;
        pic->kern.coef[l].a = pic->kern.cs[l] > 0 ? Q / pic->kern.cs[l] : 0.0;
        pic->kern.coef[l].b = pic->kern.cs[l] > 0 ? 0.0 : e1;
      }
    }
    PetscCall(VecRestoreArrayRead(pic->state, &sg));
    pic->diag.nfloor += nflag;
  }
  PetscFunctionReturn(0);
}

/* Sorted particles change source cell once per gas cell and destination run about once per
   cell; what the pass met beyond that is the disorder that the exchange and the open ends left.
   Sort again when it costs more per step than a sort amortised over about 1/threshold steps
   would. The decision depends on this step's order only (no history), so that a restart from a
   checkpoint takes it at the same steps. */
static PetscErrorCode SortIfDisordered(PIC pic, const PICLeaving *pout)
{
  const PICLeaving out = *pout;

  PetscFunctionBegin;
  pic->diag.nsrcruns += out.nsrc;
  pic->diag.ndstruns += out.ndst;
  if (pic->sortthreshold > 0) {
    const PetscInt excess = out.nsrc + out.ndst - 2 * (pic->xm + 2);
    PetscInt       nn;
    PetscCall(DMSwarmGetLocalSize(pic->sw, &nn));
    if (excess > 0 && (PetscReal)excess >= pic->sortthreshold * (PetscReal)nn) {
      PetscCall(PetscInfo(pic, "sorting %" PetscInt_FMT " particles: %" PetscInt_FMT " source and %" PetscInt_FMT " destination runs in %" PetscInt_FMT " cells\n", nn, out.nsrc, out.ndst, pic->xm));
      PetscCall(PICParticlesSort(pic));
    }
  }
  PetscFunctionReturn(0);
}

/*
   The Lagrangian stage after a successful PICEulerStage: (18) needs the sum of the floored
   particle energies of a cell. Where no particle of a cell can go negative (the cell's lowest
   particle energy plus the increment is >= 0) that sum is known from the deposit; only if
   some cell needs the floor is there a first pass over the particles to sum it.
*/
PetscErrorCode PICParticleStage(PIC pic, PetscReal tau)
{
  PICFields  f;
  PICLeaving out = {0, 0, {0, 0}, {0, 0}, 0, 0};
  PetscInt   n, nleave;
  PetscReal *A, *Em;

  PetscFunctionBegin;
  PetscCall(PetscLogStagePush(PIC_StageParticles));
  PetscCall(PetscLogEventBegin(PIC_Particles, 0, 0, 0, 0));
  PetscCall(DMSwarmGetLocalSize(pic->sw, &n));
  PetscCall(PICParticlesGetFields(pic, &f));
  PetscCall(FloorPass(pic, n, &f));
  /* the pass clears the accumulators as it reaches their cells (PICDest's zhi) */
  PetscCall(VecGetArray(pic->lacc, &A));
  PetscCall(VecGetArray(pic->lemin, &Em));
  /* the kernel is chosen once per pass: the built-in interpolations are instantiations of the
     fused loop; a registered one fills the velocities of all particles first, in one call */
  if (pic->interp.kind == PIC_KERNEL_ARRAY) {
    PICParticleMethod *pm = PICGetParticleMethod(pic);
    if (!pm->vready) {
      PetscInt bad;
      PetscCall(PICParticlesRestoreFields(pic, &f));
      PetscCall(PICParticlesExternalVelocities(pic, tau, &bad));
      PetscCheck(bad < 0, PETSC_COMM_SELF, PETSC_ERR_NOT_CONVERGED, "the jacobian density factor of a particle in cell %" PetscInt_FMT " is not positive (dt %g): the scheme's trystep must call PICParticlesExternalVelocities() to fail such a step", bad, (double)tau);
      PetscCall(PICParticlesGetFields(pic, &f));
    }
    pm->vready = PETSC_FALSE;
  }
  PetscCall(PICParticlePassISA(pic, NULL));
  {
    /* the entry point of the rules: the pressure average and energy exchange of particle densities */
    const int rules = f.rho && pic->pavg == PIC_PRESSURE_VOLUME ? (PICExchangeByVolume(pic) ? 2 : 1) : 0;
    nleave          = (*PassOfISA[rules])(pic, tau, n, &f, A, Em, &out);
  }
  PetscCheck(nleave >= 0, PETSC_COMM_SELF, PETSC_ERR_PLIB, "particle %" PetscInt_FMT " moved more than one cell in one step (dt %g): the CFL bound was violated", -1 - nleave, (double)tau);
  if (f.rho && !pic->eos.stiffened) PetscCall(PICDepositParticlePressures(pic, n, &f, A));
  pic->diag.particlesteps += n;
  /* the open ends: work through the end faces, particles that left, particles that enter */
  for (PetscInt side = 0; side < 2; side++) {
    PICNeumaierAdd(&pic->ends.inenergy[side], &pic->ends.inenergyc[side], pic->ends.bwork[side] - out.e[side]);
    PICNeumaierAdd(&pic->ends.inmass[side], &pic->ends.inmassc[side], -out.m[side]);
  }
  if (out.overflow) {
    /* the list was too short: collect the particles that left again (they stay outside the
       domain until removed), in a longer list */
    PetscCall(PetscFree(PICMig(pic)->removed));
    PICMig(pic)->nremovedmax = 2 * out.n;
    PetscCall(PetscMalloc1(PICMig(pic)->nremovedmax, &PICMig(pic)->removed));
    out.n = 0;
    for (PetscInt k = 0; k < n; k++)
      if (f.x[k] < pic->xmin || f.x[k] > pic->xmax) PICMig(pic)->removed[out.n++] = k;
  }
  if (pic->mat.n >= 2 && out.n) {
    /* several materials: what left through the open ends, material by material (the summary's
       balance of each) */
    const PetscInt64 *pid;
    PetscCall(DMSwarmGetField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
    for (PetscInt j = 0; j < out.n; j++) {
      const PetscInt k = PICMig(pic)->removed[j], q = PICParticleMaterial(pid[k]);
      PICNeumaierAdd(&pic->mat.inmass[2 * q], &pic->mat.inmass[2 * q + 1], -f.m[k]);
    }
    PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
  }
  if (PICMig(pic)->nnbr) {
    if (nleave > PICMig(pic)->nleaversmax) {
      /* the list was too short: collect the leavers again, in a longer list */
      PetscCall(PetscFree(PICMig(pic)->leavers));
      PICMig(pic)->nleaversmax = 2 * nleave;
      PetscCall(PetscMalloc1(PICMig(pic)->nleaversmax, &PICMig(pic)->leavers));
      nleave = 0;
      for (PetscInt k = 0; k < n; k++) {
        const PetscInt c = PICCellOfGrid(pic, f.x[k]);
        if (f.x[k] >= pic->xmin && f.x[k] <= pic->xmax && (c < pic->xs || c >= pic->xs + pic->xm)) PICMig(pic)->leavers[nleave++] = k;
      }
    }
    /* the migration: the exchange, the removal of what left, the arrivals */
    PetscCall(PetscLogStagePush(PIC_StageMigrate));
    PetscCall(PetscLogEventBegin(PIC_Migrate, 0, 0, 0, 0));
    PetscCall(PICParticlesExchange(pic, &f, nleave));
  } else nleave = 0;
  PetscCall(PICParticlesRestoreFields(pic, &f));
  /* the particles that left the domain and those sent away out, what arrived in */
  {
    PetscInt nin = 0, first;
    for (PetscInt q = 0; q < PICMig(pic)->nnbr; q++) nin += PICMig(pic)->nrecv[q];
    PetscCall(PICParticlesCompact(pic, out.n, PICMig(pic)->removed, nleave, PICMig(pic)->leavers, nin, &first));
    if (PICMig(pic)->nnbr) {
      PetscCall(PICParticlesUnpack(pic, first));
      PetscCall(PetscLogEventEnd(PIC_Migrate, 0, 0, 0, 0));
      PetscCall(PetscLogStagePop());
    }
  }
  PetscCall(PICInflowParticles(pic, tau, A, Em));
  PetscCall(VecRestoreArray(pic->lacc, &A));
  PetscCall(VecRestoreArray(pic->lemin, &Em));
  /* re-sort if the pass met more disorder than a sort costs */
  PetscCall(SortIfDisordered(pic, &out));
  PetscCall(PetscLogEventEnd(PIC_Particles, 0, 0, 0, 0));
  PetscCall(PetscLogStagePop());
  PetscFunctionReturn(0);
}
