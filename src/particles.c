/*
   Particles: creation, the fused particle stage (transfer, move, deposit), migration and the
   conservation totals.

   PETSc 3.18's DMSwarm PIC path does not work with a 1D DMDA (petsc-notes.md: point location,
   insertion, sorting and projection all fail or lose particles in 1D). picgas therefore uses a
   DMSWARM_BASIC swarm, locates particles itself on the uniform grid (one multiply), deposits
   into a ghosted DMDA vector that DMLocalToGlobal sums, and migrates with the rank field.
*/
#include "picimpl.h"

static const char *const PIC_FIELD_M = "m", *const PIC_FIELD_U = "u", *const PIC_FIELD_E = "e", *const PIC_FIELD_RHO = "rho";

/* Neumaier's compensated sum: the totals are then independent of the particle order (and of
   the rank count) to the last bit in practice, so "mass is conserved exactly" is checkable. */
static inline void NeumaierAdd(PetscReal *s, PetscReal *c, PetscReal v)
{
  const PetscReal t = *s + v;
  if (PetscAbsReal(*s) >= PetscAbsReal(v)) *c += (*s - t) + v;
  else *c += (v - t) + *s;
  *s = t;
}

PetscErrorCode PICParticlesGetFields(PIC pic, PICFields *f)
{
  PetscFunctionBegin;
  PetscCall(DMSwarmGetField(pic->sw, DMSwarmPICField_coor, NULL, NULL, (void **)&f->x));
  PetscCall(DMSwarmGetField(pic->sw, PIC_FIELD_M, NULL, NULL, (void **)&f->m));
  PetscCall(DMSwarmGetField(pic->sw, PIC_FIELD_U, NULL, NULL, (void **)&f->u));
  PetscCall(DMSwarmGetField(pic->sw, PIC_FIELD_E, NULL, NULL, (void **)&f->e));
  f->rho = NULL;
  if (pic->scheme.ops.individual) PetscCall(DMSwarmGetField(pic->sw, PIC_FIELD_RHO, NULL, NULL, (void **)&f->rho));
  PetscFunctionReturn(0);
}

PetscErrorCode PICParticlesRestoreFields(PIC pic, PICFields *f)
{
  PetscFunctionBegin;
  PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmPICField_coor, NULL, NULL, (void **)&f->x));
  PetscCall(DMSwarmRestoreField(pic->sw, PIC_FIELD_M, NULL, NULL, (void **)&f->m));
  PetscCall(DMSwarmRestoreField(pic->sw, PIC_FIELD_U, NULL, NULL, (void **)&f->u));
  PetscCall(DMSwarmRestoreField(pic->sw, PIC_FIELD_E, NULL, NULL, (void **)&f->e));
  if (f->rho) PetscCall(DMSwarmRestoreField(pic->sw, PIC_FIELD_RHO, NULL, NULL, (void **)&f->rho));
  PetscFunctionReturn(0);
}

/* Spare room of the swarm beyond its particles: DMSwarm zeroes all of it on every change of the
   local size, so it is kept to a few cells' worth of particles (it was a tenth of the particles,
   zeroed twice per step: about 10 % of the particle pass's memory traffic) */
static inline PetscInt SwarmBuffer(PIC pic)
{
  return PetscMax(64, 4 * pic->ppc);
}

/* The swarm with the fields the scheme needs (x m u e, and rho for the individual scheme), no
   particles yet: PICParticlesCreate() fills it from the scene, a restart from a checkpoint. */
PetscErrorCode PICParticlesCreateSwarm(PIC pic)
{
  MPI_Comm comm = PetscObjectComm((PetscObject)pic);

  PetscFunctionBegin;
  PetscCall(DMCreate(comm, &pic->sw));
  PetscCall(PetscObjectSetName((PetscObject)pic->sw, "particles"));
  PetscCall(DMSetType(pic->sw, DMSWARM));
  PetscCall(DMSetDimension(pic->sw, 1));
  PetscCall(DMSwarmSetType(pic->sw, DMSWARM_BASIC));
  PetscCall(DMSwarmRegisterPetscDatatypeField(pic->sw, DMSwarmPICField_coor, 1, PETSC_REAL));
  PetscCall(DMSwarmRegisterPetscDatatypeField(pic->sw, PIC_FIELD_M, 1, PETSC_REAL));
  PetscCall(DMSwarmRegisterPetscDatatypeField(pic->sw, PIC_FIELD_U, 1, PETSC_REAL));
  PetscCall(DMSwarmRegisterPetscDatatypeField(pic->sw, PIC_FIELD_E, 1, PETSC_REAL));
  /* the classic scheme needs no particle density */
  if (pic->scheme.ops.individual) PetscCall(DMSwarmRegisterPetscDatatypeField(pic->sw, PIC_FIELD_RHO, 1, PETSC_REAL));
  PetscCall(DMSwarmFinalizeFieldRegister(pic->sw));
  PetscFunctionReturn(0);
}

/* Create the swarm with the fields the scheme needs, and ppc particles per owned cell, evenly
   spaced, carrying the scene's initial state at their positions. Cells where the scene's
   density is zero get no particles (vacuum). */
PetscErrorCode PICParticlesCreate(PIC pic)
{
  MPI_Comm    comm = PetscObjectComm((PetscObject)pic);
  PetscInt    nmax = pic->xm * pic->ppc, n = 0, *rank;
  PetscReal  *x, *rho, *u, *e;
  PICFields   f;
  PetscMPIInt r;

  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(comm, &r));
  PetscCall(PICParticlesCreateSwarm(pic));

  PetscCall(PetscMalloc4(nmax, &x, nmax, &rho, nmax, &u, nmax, &e));
  for (PetscInt i = 0; i < pic->xm; i++)
    for (PetscInt j = 0; j < pic->ppc; j++) x[i * pic->ppc + j] = PICCellPoint(pic, pic->xs + i, (j + 0.5) / pic->ppc);
  PetscCall((*pic->scene.initial)(pic, nmax, x, rho, u, e, pic->scene.initialctx));
  for (PetscInt k = 0; k < nmax; k++) {
    PetscCheck(rho[k] >= 0 && e[k] >= 0 && !PetscIsInfOrNanReal(u[k]), PETSC_COMM_SELF, PETSC_ERR_USER_INPUT,
               "scene '%s' gave an invalid initial state at x = %g (rho %g, u %g, e %g): need rho >= 0, e >= 0, finite u", pic->scene.name, (double)x[k], (double)rho[k], (double)u[k], (double)e[k]);
    if (rho[k] > 0) n++;
  }
  PetscCall(DMSwarmSetLocalSizes(pic->sw, n, SwarmBuffer(pic)));
  PetscCall(PICParticlesGetFields(pic, &f));
  n = 0;
  for (PetscInt k = 0; k < nmax; k++) {
    if (!(rho[k] > 0)) continue;
    f.x[n] = x[k];
    f.m[n] = rho[k] * pic->hw[pic->xs + k / pic->ppc] / pic->ppc;
    f.u[n] = u[k];
    f.e[n] = e[k];
    if (f.rho) f.rho[n] = rho[k];
    n++;
  }
  PetscCall(PICParticlesRestoreFields(pic, &f));
  PetscCall(DMSwarmGetField(pic->sw, DMSwarmField_rank, NULL, NULL, (void **)&rank));
  for (PetscInt k = 0; k < n; k++) rank[k] = r;
  PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmField_rank, NULL, NULL, (void **)&rank));
  PetscCall(PetscFree4(x, rho, u, e));
  PetscFunctionReturn(0);
}

/* Deposit sums of a run of consecutive particles in one cell, kept in registers */
typedef struct {
  PetscReal M, C, MU, MU2, ME, MP, Em;
} PICRun;

/* Adds a run into the accumulators of local cell l; the mass with its compensation (TwoSum,
   since the run may be larger than what the cell holds). */
static PIC_ALWAYS_INLINE void RunFlush(const PICRun *r, PetscReal *restrict A, PetscReal *restrict Em, PetscInt l)
{
  PetscReal      *a = A + l * PIC_NA;
  const PetscReal s = a[PIC_A_M] + r->M, bb = s - a[PIC_A_M];
  a[PIC_A_MC] += ((a[PIC_A_M] - (s - bb)) + (r->M - bb)) + r->C;
  a[PIC_A_M] = s;
  a[PIC_A_MU] += r->MU;
  a[PIC_A_MU2] += r->MU2;
  a[PIC_A_ME] += r->ME;
  a[PIC_A_MP] += r->MP;
  Em[l] = PetscMin(Em[l], r->Em);
}

static PIC_ALWAYS_INLINE void RunReset(PICRun *r)
{
  r->M = r->C = r->MU = r->MU2 = r->ME = r->MP = 0;
  r->Em = PETSC_MAX_REAL;
}

/* Sum the local accumulators (ghost cells hold the deposits of particles that left the rank)
   over ranks into the owned cells. */
PetscErrorCode PICParticlesReduce(PIC pic)
{
  VecScatter gtol;

  PetscFunctionBegin;
  PetscCall(VecSet(pic->acc, 0.0));
  PetscCall(DMLocalToGlobalBegin(pic->daacc, pic->lacc, ADD_VALUES, pic->acc));
  PetscCall(DMLocalToGlobalEnd(pic->daacc, pic->lacc, ADD_VALUES, pic->acc));
  /* DMLocalToGlobal of a DMDA knows only ADD and INSERT; the minimum goes through the DMDA's
     own scatter in reverse */
  PetscCall(DMDAGetScatter(pic->damin, &gtol, NULL));
  PetscCall(VecSet(pic->emin, PETSC_MAX_REAL));
  PetscCall(VecScatterBegin(gtol, pic->lemin, pic->emin, MIN_VALUES, SCATTER_REVERSE));
  PetscCall(VecScatterEnd(gtol, pic->lemin, pic->emin, MIN_VALUES, SCATTER_REVERSE));
  PetscFunctionReturn(0);
}

/* Particle pressures p(rho_k, e_k) of the n local particles into pic->pbuf, by one call of a
   registered (non-stiffened) equation of state: the individual scheme's (21) for such an EOS */
static PetscErrorCode ParticlePressures(PIC pic, PetscInt n, PICFields *f)
{
  PetscFunctionBegin;
  if (n > pic->npbuf) {
    PetscCall(PetscFree(pic->pbuf));
    pic->npbuf = PetscMax(n + n / 10, 2 * pic->npbuf);
    PetscCall(PetscMalloc1(pic->npbuf, &pic->pbuf));
  }
  if (n) PetscCall((*pic->eos.pressure)(pic, n, f->rho, f->e, pic->pbuf, pic->eos.ctx));
  PetscFunctionReturn(0);
}

/* The general-EOS path of the individual scheme after the particle pass: the fused pass
   deposited sum m rho_k e_k (exact only for a stiffened gas); replace it by sum m p_k of the
   moved particles, in their new cells. Particles that left through an open end (outside the
   domain) are not deposited, as in the pass; a particle that crossed a periodic end is
   deposited where its wrapped position is (the ghost cell beyond the end if its cell is not on
   this rank), which after the ghost sum is the same cell. */
static PetscErrorCode DepositParticlePressures(PIC pic, PetscInt n, PICFields *f, PetscReal *A)
{
  const PetscInt gxs = pic->gxs, gxm = pic->gxm, N = pic->cells;

  PetscFunctionBegin;
  PetscCall(ParticlePressures(pic, n, f));
  for (PetscInt l = 0; l < gxm; l++) A[l * PIC_NA + PIC_A_MP] = 0;
  for (PetscInt k = 0, g = 0; k < n; k++) {
    PetscInt l;
    if (f->x[k] < pic->xmin || f->x[k] > pic->xmax) continue;
    l = (g = PICCellOfGridNear(pic, f->x[k], g)) - gxs;
    if (l < 0) l += N;
    else if (l >= gxm) l -= N;
    PetscCheck(l >= 0 && l < gxm, PETSC_COMM_SELF, PETSC_ERR_PLIB, "particle %" PetscInt_FMT " at x = %g is not in a local cell", k, (double)f->x[k]);
    A[l * PIC_NA + PIC_A_MP] += f->m[k] * pic->pbuf[k];
  }
  PetscFunctionReturn(0);
}

/* Deposit of all particles from scratch (set-up); the time loop deposits inside the particle
   stage instead. */
PetscErrorCode PICParticlesDeposit(PIC pic)
{
  PICFields       f;
  PetscReal      *A, *Em;
  PetscInt        n;

  PetscFunctionBegin;
  PetscCall(PetscLogEventBegin(PIC_Deposit, 0, 0, 0, 0));
  PetscCall(DMSwarmGetLocalSize(pic->sw, &n));
  PetscCall(PICParticlesGetFields(pic, &f));
  PetscCall(VecSet(pic->lacc, 0.0));
  PetscCall(VecSet(pic->lemin, PETSC_MAX_REAL));
  PetscCall(VecGetArray(pic->lacc, &A));
  PetscCall(VecGetArray(pic->lemin, &Em));
  if (f.rho && !pic->eos.stiffened) PetscCall(ParticlePressures(pic, n, &f));
  for (PetscInt k = 0, g = 0; k < n; k++) {
    const PetscInt  l  = (g = PICCellOfGridNear(pic, f.x[k], g)) - pic->gxs;
    const PetscReal mk = f.m[k], uk = f.u[k], ek = f.e[k];
    PICRun          r;
    RunReset(&r);
    r.M   = mk;
    r.MU  = mk * uk;
    r.MU2 = mk * uk * uk;
    r.ME  = mk * ek;
    r.MP  = f.rho ? (pic->eos.stiffened ? mk * f.rho[k] * ek : mk * pic->pbuf[k]) : 0.0;
    r.Em  = ek;
    RunFlush(&r, A, Em, l);
  }
  PetscCall(VecRestoreArray(pic->lacc, &A));
  PetscCall(VecRestoreArray(pic->lemin, &Em));
  PetscCall(PICParticlesRestoreFields(pic, &f));
  PetscCall(PICParticlesReduce(pic));
  PetscCall(PetscLogEventEnd(PIC_Deposit, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

/*
   The particle stage of one step, in a single pass over the particles: energy increment (17)
   with the normalisation (18), new velocity, density factor (25), the move with the
   interpolated face velocity, and the deposit (19)-(22) of the moved particle for the next
   step. quad and indiv are compile-time constants at each call site, so the compiler makes
   four loops without branches on them.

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
   without branches, vectorised), phase B commits and deposits them in order */
#define PIC_CHUNK 128

/*
   The destination of a moved particle k (xn, with ek, uk, rk, mk) and its deposit: the short
   path when it lands in the current run's cell, else the ends of the domain, a neighbour rank, a
   new run. A particle gone through an open end is not deposited (the break leaves the
   do-while); a particle that moved more than a cell ends the pass (FAIL).
*/
#define PIC_DEPOSIT(SN, FAIL) \
  do { \
    PetscReal sn = nonu ? 0.0 : SN - curd; \
    if (PetscUnlikely(nonu ? !(xn >= dxl && xn < dxr) : !(sn >= 0 && sn < 1))) { \
      PetscInt ln = (nonu ? PICCellOfFacesNear(xn, xf, N, (PetscInt)cd) : PICCellOf(xn, xmin, hinv, N)) - gxs; \
      if (PetscUnlikely(xn < xmin || xn > xmax)) { \
        const PetscInt side = xn > xmax; \
        if (pic->bc[side] == PIC_BC_WALL) { \
          /* the face velocity vanishes at a wall, so this only catches round-off and the \
             quadratic interpolant's overshoot */ \
          xn = side ? 2.0 * xmax - xn : 2.0 * xmin - xn; \
          ln = (nonu ? PICCellOfFacesNear(xn, xf, N, (PetscInt)cd) : PICCellOf(xn, xmin, hinv, N)) - gxs; \
        } else if (pic->bc[side] == PIC_BC_PERIODIC) { \
          /* stored wrapped; deposited in the ghost cell beyond the end, which the periodic \
             DMDA sums into the cell at the other end */ \
          ln = (side ? N : -1) - gxs; \
          xn = side ? xn - (xmax - xmin) : xn + (xmax - xmin); \
        } else { /* outflow, or an inflow end the gas leaves through: the particle is gone */ \
          x[k] = xn; \
          out->m[side] += mk; \
          out->e[side] += mk * (ek + 0.5 * uk * uk); \
          if (out->n < pic->nremovedmax) pic->removed[out->n] = k; \
          else out->overflow = 1; \
          out->n++; \
          break; \
        } \
      } \
      if (PetscUnlikely(ln < lo || ln >= hi)) { /* to a neighbour rank */ \
        if (nleave < pic->nleaversmax) pic->leavers[nleave] = k; \
        nleave++; \
      } \
      if (ln != cur) { \
        /* a particle may cross at most one face per step (CFL < 1); the ghost layer is one cell */ \
        if (PetscUnlikely(ln < 0 || ln >= pic->gxm)) { \
          nleave = -1 - k; \
          FAIL; \
        } \
        if (cur >= 0) { \
          const PICRun r = {rM, rC, rMU, rMU2, rME, rMP, rEm}; \
          RunFlush(&r, A, Em, cur); \
        } \
        rM = rC = rMU = rMU2 = rME = rMP = 0; \
        rEm  = PETSC_MAX_REAL; \
        cur  = ln; \
        if (ln >= flo && ln < fhi) { \
          curd = (PetscReal)(ln + gxs); \
          if (nonu) { \
            dxl = xf[ln + gxs]; \
            dxr = xf[ln + gxs + 1]; \
          } \
        } else { \
          curd = -PETSC_MAX_REAL; \
          dxl  = PETSC_MAX_REAL; \
          dxr  = -PETSC_MAX_REAL; \
        } \
        ndst++; \
      } \
    } \
    x[k] = xn; \
    { \
      const PetscReal t = rM + mk; /* Fast2Sum: the run's sum is never smaller than one mass */ \
      rC += (rM - t) + mk; \
      rM = t; \
    } \
    rMU += mk * uk; \
    rMU2 += mk * uk * uk; \
    rME += mk * ek; \
    if (indiv) rMP += mk * rk * ek; \
    rEm = PetscMin(rEm, ek); \
  } while (0)

/* The interpolated face velocity at xi in the source cell: linear; the uniform grid's
   quadratic with the centre term sq/4; the non-uniform grid's with sq = 4 (v(m) - (fl + fr)/2)
   from the weights of grid.c */
#define PIC_VELOCITY(XI) (!quad ? sfl + sdf * (XI) : (nonu ? sfl + sdf * (XI) + (XI) * (1.0 - (XI)) * sq : sfl + sdf * (XI) + 0.25 * (XI) * (1.0 - (XI)) * sq))

/*
   nonu: a non-uniform grid. A particle is then in the cell whose faces enclose it, tested by
   comparison with the two faces (the same test as PICCellOfFaces(), so that every part of the
   code puts it in the same cell), and xi = (x - x_{c-1/2})/h_c. On the uniform grid the cell
   is floor((x - xmin)/h) and xi its fraction, as before.
*/
static PIC_ALWAYS_INLINE PetscInt ParticleKernel(PIC pic, PetscReal tau, PetscInt n, PICFields *f, PetscReal *restrict A, PetscReal *restrict Em, PICLeaving *out, const PetscBool quad, const PetscBool indiv, const PetscReal *restrict vext, const PetscBool nonu)
{
  PetscReal *restrict x = f->x, *restrict u = f->u, *restrict e = f->e, *restrict rho = f->rho;
  const PetscReal *restrict m = f->m;
  const PICCoef *restrict cf = pic->coef;
  const PetscReal *restrict xf = pic->xf, *restrict hiw = pic->hiw, *restrict qw = pic->qw;
  const PetscReal xmin = pic->xmin, xmax = pic->xmax, hinv = 1.0 / pic->h;
  const PetscInt  gxs = pic->gxs, N = pic->cells, lo = pic->xs - gxs, hi = pic->xs + pic->xm - gxs;
  /* a destination run may take the short path if its cell is owned and not at an end of the
     domain: then a particle that lands in it has neither left the domain nor the rank */
  const PetscInt  flo = PetscMax(lo, 1 - gxs), fhi = PetscMin(hi, N - 1 - gxs);
  PetscInt        nleave = 0, cur = -1, nsrc = 0, ndst = 0, k = 0;
  /* the run's sums live in scalars (registers), not in a struct the compiler may keep in memory */
  PetscReal       rM = 0, rC = 0, rMU = 0, rMU2 = 0, rME = 0, rMP = 0, rEm = PETSC_MAX_REAL;
  /* the destination run's cell as a real (a huge negative value: no short path), and the
     source cell with its coefficients; the face terms are formed as the lookup would form them.
     On a non-uniform grid the two cells are given by their faces (an empty interval: none). */
  PetscReal       curd = -PETSC_MAX_REAL, cd = -PETSC_MAX_REAL;
  PetscReal       dxl = PETSC_MAX_REAL, dxr = -PETSC_MAX_REAL, sxl = PETSC_MAX_REAL, sxr = -PETSC_MAX_REAL, shi = 0;
  PetscReal       sde = 0, sa = 0, sb = 0, su1 = 0, srho = 0, sfl = 0, sdf = 0, sq = 0;
  /* phase A's results: in the source cell (1) or not (0), new position, energy, density */
  PetscReal       tok[PIC_CHUNK], txn[PIC_CHUNK], tsn[PIC_CHUNK], tek[PIC_CHUNK], trk[PIC_CHUNK];

  while (k < n) {
    const PetscReal s  = nonu ? 0.0 : (x[k] - xmin) * hinv;
    PetscReal       xi = nonu ? (x[k] - sxl) * shi : s - cd;
    PetscInt        len, j;
    if (PetscUnlikely(nonu ? !(x[k] >= sxl && x[k] < sxr) : !(xi >= 0 && xi < 1))) {
      /* another source cell: s - c is exact for s in [c, c+1), so a particle of the current
         cell gets the xi that the lookup would give */
      /* sorted particles: the next source cell is usually the one after the last */
      const PetscInt c = nonu ? PICCellOfFacesNear(x[k], xf, N, cd >= 0 ? (PetscInt)cd + 1 : 0) : PICCellOf(x[k], xmin, hinv, N), l = c - gxs;
      cd   = (PetscReal)c;
      if (nonu) {
        sxl = xf[c];
        sxr = xf[c + 1];
        shi = hiw[c];
        xi  = (x[k] - sxl) * shi;
      } else xi = s - cd;
      sde  = cf[l].de;
      sa   = cf[l].a;
      sb   = cf[l].b;
      su1  = cf[l].u1;
      srho = cf[l].rho;
      sfl  = cf[l - 1].face;
      sdf  = cf[l].face - cf[l - 1].face;
      /* In each cell the parabola through its two faces and, at its centre, the mean of the
         two three-face parabolas (c-3/2, c-1/2, c+1/2 and c-1/2, c+1/2, c+3/2) there. The
         literal "three nearest faces" switches parabola at the cell centre and jumps there by
         a third difference of the face velocities, O(jump) at a shock: particles then pile up
         at the centres of shocked cells and the time step collapses on fine grids. This one is
         continuous, interpolates the faces and is exact for quadratics. */
      if (quad && !nonu) sq = cf[l - 1].face + cf[l].face - cf[l - 2].face - cf[l + 1].face;
      if (quad && nonu) sq = qw[4 * c] * cf[l - 2].face + qw[4 * c + 1] * cf[l - 1].face + qw[4 * c + 2] * cf[l].face + qw[4 * c + 3] * cf[l + 1].face;
      nsrc++;
      if (PetscUnlikely(nonu ? !(x[k] >= sxl && x[k] < sxr) : !(xi >= 0 && xi < 1))) {
        /* a particle at the right end of the last cell (s = N, xi = 1): on its own */
        const PetscReal mk = m[k], ek = PetscMax(e[k] + sde, 0.0) * sa + sb, uk = su1;
        PetscReal       rk = 0, v, xn;
        if (vext) v = vext[k];
        else v = PIC_VELOCITY(xi);
        xn   = x[k] + tau * v;
        u[k] = uk;
        e[k] = ek;
        if (indiv) rho[k] = rk = rho[k] * srho;
        PIC_DEPOSIT((xn - xmin) * hinv, goto done);
        k++;
        continue;
      }
    }
    /* phase A: the chunk from k computed as if all its particles were in this source cell */
    len = PetscMin(PIC_CHUNK, n - k);
    PetscReal in = 0; /* how many are in this cell: a sum of ones and zeros, exact in any order */
#pragma omp simd reduction(+ : in)
    for (j = 0; j < len; j++) {
      const PetscReal xk = x[k + j];
      const PetscReal xj = nonu ? (xk - sxl) * shi : (xk - xmin) * hinv - cd;
      PetscReal       v;
      if (nonu) tok[j] = (xk >= sxl && xk < sxr) ? 1.0 : 0.0;
      else tok[j] = (xj >= 0 && xj < 1) ? 1.0 : 0.0;
      in += tok[j];
      tek[j] = PetscMax(e[k + j] + sde, 0.0) * sa + sb;
      if (indiv) trk[j] = rho[k + j] * srho;
      if (vext) v = vext[k + j]; /* a registered whole-pass kernel filled them before the pass */
      else v = PIC_VELOCITY(xj);
      txn[j] = xk + tau * v;
      if (!nonu) tsn[j] = (txn[j] - xmin) * hinv;
    }
    /* phase B: in order, the particles of this source cell: the whole chunk (the usual case)
       or up to the first particle of another cell (the first is of this one) */
    {
      PetscInt mm = len, k0 = k;
      if (in != len)
        for (mm = 1; mm < len && tok[mm] != 0;) mm++;
      for (j = 0; j < mm; j++) {
        const PetscReal mk = m[k0 + j], ek = tek[j], uk = su1, rk = indiv ? trk[j] : 0;
        PetscReal       xn = txn[j];
        k       = k0 + j;
        u[k]    = uk;
        e[k]    = ek;
        if (indiv) rho[k] = rk;
        PIC_DEPOSIT(tsn[j], goto done);
      }
      k = k0 + mm;
    }
  }
done:
  if (cur >= 0) {
    const PICRun r = {rM, rC, rMU, rMU2, rME, rMP, rEm};
    RunFlush(&r, A, Em, cur);
  }
  out->nsrc = nsrc;
  out->ndst = ndst;
  return nleave;
}
#undef PIC_DEPOSIT
#undef PIC_VELOCITY

/*
   Gas entering through an inflow end (or an outflow end the flow has turned into): a column of
   particles of the inflow state, spaced as at the start (h/ppc), waits beyond the end and moves
   in with the end face's velocity; those that have crossed it become particles (deposited here,
   before the accumulators are summed).
*/
static PetscErrorCode InflowParticles(PIC pic, PetscReal tau, PetscReal *A, PetscReal *Em)
{
  PetscMPIInt r;

  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(PetscObjectComm((PetscObject)pic), &r));
  for (PetscInt side = 0; side < 2; side++) {
    const PetscReal d = tau * (side ? -pic->bvel[side] : pic->bvel[side]);
    const PetscReal spacing = pic->hw[side ? pic->cells - 1 : 0] / pic->ppc; /* as at the start */
    const PetscBool f0rho = pic->scheme.ops.individual;
    PetscReal       w[3], ek, s, pk;
    PetscInt        k = 0, n0, *rank;
    PICFields       f;
    if (!(pic->bc[side] == PIC_BC_INFLOW || pic->bc[side] == PIC_BC_OUTFLOW) || !(side ? pic->xs + pic->xm == pic->cells : pic->xs == 0) || !(d > 0)) continue;
    if (pic->bc[side] == PIC_BC_INFLOW) {
      PetscCall(PetscArraycpy(w, pic->inflow[side], 3));
      ek = pic->inflowe[side];
    } else {
      /* gas flowing in through an outflow end: the zero-gradient ghost is the boundary cell,
         so what enters has that cell's density, new velocity and new specific energy */
      const PetscInt   b = side ? pic->cells - 1 : 0;
      const PetscReal *sg;
      PetscCall(VecGetArrayRead(pic->state, &sg));
      w[0] = sg[(b - pic->xs) * PIC_NF + PIC_F_RHO];
      ek   = sg[(b - pic->xs) * PIC_NF + PIC_F_E] + pic->coef[b - pic->gxs].de;
      PetscCall(VecRestoreArrayRead(pic->state, &sg));
      w[1] = pic->coef[b - pic->gxs].u1;
      if (!(w[0] > 0)) continue;
    }
    /* what the individual scheme deposits of these particles: m rho e for a stiffened gas, m p
       for another EOS */
    pk = 0;
    if (f0rho && !pic->eos.stiffened) PetscCall(PICEOSPressureStrided(pic, 1, 1, &w[0], &ek, &pk));
    for (s = pic->inshift[side]; s <= d; s += spacing) k++;
    if (!k) {
      pic->inshift[side] -= d;
      continue;
    }
    PetscCall(DMSwarmGetLocalSize(pic->sw, &n0));
    PetscCall(DMSwarmAddNPoints(pic->sw, k));
    PetscCall(PICParticlesGetFields(pic, &f));
    PetscCall(DMSwarmGetField(pic->sw, DMSwarmField_rank, NULL, NULL, (void **)&rank));
    s = pic->inshift[side];
    for (PetscInt j = n0; j < n0 + k; j++, s += spacing) {
      const PetscReal mk = w[0] * spacing;
      const PetscInt  l  = PICCellOfGrid(pic, side ? pic->xmax - (d - s) : pic->xmin + (d - s)) - pic->gxs;
      PICRun          run = {mk, 0, mk * w[1], mk * w[1] * w[1], mk * ek, pic->eos.stiffened ? mk * w[0] * ek : mk * pk, ek};
      f.x[j]             = side ? pic->xmax - (d - s) : pic->xmin + (d - s);
      f.m[j]             = mk;
      f.u[j]             = w[1];
      f.e[j]             = ek;
      if (f.rho) f.rho[j] = w[0];
      rank[j] = r;
      RunFlush(&run, A, Em, l);
      NeumaierAdd(&pic->inmass[side], &pic->inmassc[side], mk);
      NeumaierAdd(&pic->inenergy[side], &pic->inenergyc[side], mk * (ek + 0.5 * w[1] * w[1]));
    }
    pic->inshift[side] = s - d;
    PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmField_rank, NULL, NULL, (void **)&rank));
    PetscCall(PICParticlesRestoreFields(pic, &f));
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode GrowBuffer(PetscReal **buf, PetscInt *max, PetscInt need)
{
  PetscFunctionBegin;
  if (need <= *max) PetscFunctionReturn(0);
  PetscCall(PetscFree(*buf));
  *max = PetscMax(need, 2 * *max);
  PetscCall(PetscMalloc1(*max, buf));
  PetscFunctionReturn(0);
}

/*
   Particle exchange with the neighbour ranks, in place of DMSwarmMigrate(): the particle pass
   lists the particles that crossed into a ghost cell, and a particle moves less than a cell per
   step, so it goes to the left or right neighbour. DMSwarmMigrate() would scan every particle
   three times and build its communication pattern with collective calls on each call (about
   1 ms per call at 2 x 200 000 particles, as long as the particle pass itself); this sends two
   messages per neighbour and touches only the particles that move.

   Part one, with the fields accessed: pack the leavers and exchange. Part two (PICUnpack),
   after the leavers have been removed: append what arrived.
*/
static PetscErrorCode PICExchange(PIC pic, PICFields *f, PetscInt nleave)
{
  const PetscInt  w = PICPackWidth(pic), n = nleave;
  MPI_Comm        comm = PetscObjectComm((PetscObject)pic);
  MPI_Request     req[8];
  PetscInt        nreq = 0;
  PetscInt64     *pid;
  PetscDataType   type;

  PetscFunctionBegin;
  PetscCall(DMSwarmGetField(pic->sw, DMSwarmField_pid, NULL, &type, (void **)&pid));
  PetscCheck(type == PETSC_INT64, PETSC_COMM_SELF, PETSC_ERR_SUP, "DMSwarm's id field is not a 64-bit integer");
  for (PetscInt q = 0; q < pic->nnbr; q++) pic->nsend[q] = 0;
  for (PetscInt q = 0; q < pic->nnbr; q++) PetscCall(GrowBuffer(&pic->sendbuf[q], &pic->sendmax[q], w * n));
  for (PetscInt j = 0; j < n; j++) {
    const PetscInt k = pic->leavers[j], c = PICCellOfGrid(pic, f->x[k]);
    PetscInt       q = (c < pic->ranges[pic->nbr[0]] || c >= pic->ranges[pic->nbr[0] + 1]) ? 1 : 0;
    PetscReal     *b;
    PetscCheck(q < pic->nnbr && c >= pic->ranges[pic->nbr[q]] && c < pic->ranges[pic->nbr[q] + 1], PETSC_COMM_SELF, PETSC_ERR_PLIB, "particle %" PetscInt_FMT " in cell %" PetscInt_FMT " left for a rank that is not a neighbour", k, c);
    b = pic->sendbuf[q] + w * pic->nsend[q]++;
    PICParticlePack(f, pid, k, b);
  }
  PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
  /* counts, then the particles; nonblocking, so a periodic ring cannot deadlock */
  for (PetscInt q = 0; q < pic->nnbr; q++) {
    PetscCallMPI(MPI_Irecv(&pic->nrecv[q], 1, MPIU_INT, pic->nbr[q], 71, comm, &req[nreq++]));
    PetscCallMPI(MPI_Isend(&pic->nsend[q], 1, MPIU_INT, pic->nbr[q], 71, comm, &req[nreq++]));
  }
  /* the first point where a rank meets its neighbours after the particle pass: the time spent
     here is mostly waiting for a neighbour whose pass took longer (load imbalance), logged
     apart from the migration itself */
  PetscCall(PetscLogStagePush(PIC_StageWait));
  PetscCall(PetscLogEventBegin(PIC_Wait, 0, 0, 0, 0));
  PetscCallMPI(MPI_Waitall(nreq, req, MPI_STATUSES_IGNORE));
  PetscCall(PetscLogEventEnd(PIC_Wait, 0, 0, 0, 0));
  PetscCall(PetscLogStagePop());
  nreq = 0;
  for (PetscInt q = 0; q < pic->nnbr; q++) {
    PetscCall(GrowBuffer(&pic->recvbuf[q], &pic->recvmax[q], w * pic->nrecv[q]));
    PetscCallMPI(MPI_Irecv(pic->recvbuf[q], (PetscMPIInt)(w * pic->nrecv[q]), MPIU_REAL, pic->nbr[q], 72, comm, &req[nreq++]));
    PetscCallMPI(MPI_Isend(pic->sendbuf[q], (PetscMPIInt)(w * pic->nsend[q]), MPIU_REAL, pic->nbr[q], 72, comm, &req[nreq++]));
  }
  PetscCallMPI(MPI_Waitall(nreq, req, MPI_STATUSES_IGNORE));
  PetscFunctionReturn(0);
}

/* Writes the particles received from the neighbours (their deposits were summed already) into
   the slots [first, first + their number), made by PICParticlesCompact(). */
static PetscErrorCode PICUnpack(PIC pic, PetscInt first)
{
  const PetscInt w = PICPackWidth(pic);
  PetscInt       total = 0, *rank;
  PetscInt64    *pid;
  PetscMPIInt    r;
  PICFields      f;

  PetscFunctionBegin;
  for (PetscInt q = 0; q < pic->nnbr; q++) total += pic->nrecv[q];
  if (!total) PetscFunctionReturn(0);
  PetscCallMPI(MPI_Comm_rank(PetscObjectComm((PetscObject)pic), &r));
  PetscCall(PICParticlesGetFields(pic, &f));
  PetscCall(DMSwarmGetField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
  PetscCall(DMSwarmGetField(pic->sw, DMSwarmField_rank, NULL, NULL, (void **)&rank));
  for (PetscInt q = 0, k = first; q < pic->nnbr; q++) {
    for (PetscInt j = 0; j < pic->nrecv[q]; j++, k++) {
      PICParticleUnpack(pic->recvbuf[q] + w * j, &f, pid, k);
      rank[k] = r;
    }
  }
  PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmField_rank, NULL, NULL, (void **)&rank));
  PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
  PetscCall(PICParticlesRestoreFields(pic, &f));
  PetscFunctionReturn(0);
}

/*
   Removes the particles of two ascending index lists (those that left the domain, those sent to
   a neighbour) and makes room for nadd more at the end, whose first index is returned in first.

   The holes are filled as DMSwarmRemovePointAtIndex() from the highest index down fills them
   (each gets the current last particle, so the particles keep the order they had before), but on
   the raw arrays of every field of the swarm and with one change of the swarm's size.
   DMSwarmRemovePointAtIndex() zeroes the swarm's whole spare buffer and may reallocate every
   field on every call.
*/
PetscErrorCode PICParticlesCompact(PIC pic, PetscInt na, const PetscInt a[], PetscInt nb, const PetscInt b[], PetscInt nadd, PetscInt *first)
{
  PetscInt n, L;

  PetscFunctionBegin;
  PetscCall(DMSwarmGetLocalSize(pic->sw, &n));
  L = n;
  if (na || nb) {
    PICFields   f;
    PetscInt64 *pid;
    PetscInt   *rank;
    PetscCall(PICParticlesGetFields(pic, &f));
    PetscCall(DMSwarmGetField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
    PetscCall(DMSwarmGetField(pic->sw, DMSwarmField_rank, NULL, NULL, (void **)&rank));
    for (PetscInt i = na - 1, j = nb - 1; i >= 0 || j >= 0;) {
      const PetscInt ia = i >= 0 ? a[i] : -1, ib = j >= 0 ? b[j] : -1, idx = ia > ib ? ia : ib;
      if (ia > ib) i--;
      else j--;
      PetscCheck(idx >= 0 && idx < L, PETSC_COMM_SELF, PETSC_ERR_PLIB, "particle %" PetscInt_FMT " to remove is not among the %" PetscInt_FMT " left", idx, L);
      L--;
      if (idx == L) continue;
      PICParticleCopy(&f, pid, L, &f, pid, idx);
      rank[idx] = rank[L];
    }
    PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmField_rank, NULL, NULL, (void **)&rank));
    PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
    PetscCall(PICParticlesRestoreFields(pic, &f));
  }
  if (L + nadd != n) PetscCall(DMSwarmSetLocalSizes(pic->sw, L + nadd, SwarmBuffer(pic)));
  *first = L;
  PetscFunctionReturn(0);
}

/*
   Sorts the local particles by cell, and inside a cell by position where they are not in order
   already: a counting sort over the cells, then every field of the swarm permuted through one
   scratch array. The particle pass keeps sorted particles sorted (the 1D move is monotone), but
   the exchange with the neighbours and the open ends append particles at the end and fill holes
   from the end; PICParticleStage() calls this when the out-of-order runs it met since the last
   sort add up to -pic_sort_threshold times the particle count. Not collective.
*/
PetscErrorCode PICParticlesSort(PIC pic)
{
  const PetscInt  xs = pic->xs, xm = pic->xm;
  PetscInt        n, *perm, *start, *rank;
  PetscReal      *tmp, *key, *fld[5];
  PetscInt64     *pid;
  PICFields       f;
  PetscMPIInt     r;

  PetscFunctionBegin;
  PetscCall(PetscLogEventBegin(PIC_Sort, 0, 0, 0, 0));
  PetscCallMPI(MPI_Comm_rank(PetscObjectComm((PetscObject)pic), &r));
  PetscCall(DMSwarmGetLocalSize(pic->sw, &n));
  PetscCall(PetscMalloc4(n, &perm, n, &tmp, n, &key, xm + 1, &start));
  PetscCall(PetscArrayzero(start, xm + 1));
  PetscCall(PICParticlesGetFields(pic, &f));
  for (PetscInt k = 0, g = 0; k < n; k++) {
    const PetscInt c = (g = PICCellOfGridNear(pic, f.x[k], g)) - xs;
    PetscCheck(c >= 0 && c < xm, PETSC_COMM_SELF, PETSC_ERR_PLIB, "particle %" PetscInt_FMT " at x = %g is not in a cell of this rank", k, (double)f.x[k]);
    start[c + 1]++;
  }
  for (PetscInt c = 0; c < xm; c++) start[c + 1] += start[c];
  /* perm[j] = the particle that goes to place j; a stable counting sort, so each cell's
     particles keep their relative order */
  {
    PetscInt *next = (PetscInt *)key; /* scratch: the next free place of each cell */
    PetscCheck(sizeof(PetscReal) >= sizeof(PetscInt), PETSC_COMM_SELF, PETSC_ERR_SUP, "PetscReal narrower than PetscInt");
    for (PetscInt c = 0; c < xm; c++) next[c] = start[c];
    for (PetscInt k = 0, g = 0; k < n; k++) perm[next[(g = PICCellOfGridNear(pic, f.x[k], g)) - xs]++] = k;
  }
  /* inside each cell by position, only where needed */
  for (PetscInt c = 0; c < xm; c++) {
    PetscBool sorted = PETSC_TRUE;
    for (PetscInt j = start[c] + 1; j < start[c + 1] && sorted; j++) sorted = (PetscBool)(f.x[perm[j - 1]] <= f.x[perm[j]]);
    if (sorted) continue;
    for (PetscInt j = start[c]; j < start[c + 1]; j++) key[j] = f.x[perm[j]];
    PetscCall(PetscSortRealWithArrayInt(start[c + 1] - start[c], key + start[c], perm + start[c]));
  }
  fld[0] = f.x;
  fld[1] = f.m;
  fld[2] = f.u;
  fld[3] = f.e;
  fld[4] = f.rho;
  for (PetscInt q = 0; q < 5; q++) {
    PetscReal *a = fld[q];
    if (!a) continue;
    for (PetscInt j = 0; j < n; j++) tmp[j] = a[perm[j]];
    PetscCall(PetscArraycpy(a, tmp, n));
  }
  PetscCall(PICParticlesRestoreFields(pic, &f));
  PetscCall(DMSwarmGetField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
  {
    PetscInt64 *t = (PetscInt64 *)tmp;
    PetscCheck(sizeof(PetscReal) == sizeof(PetscInt64), PETSC_COMM_SELF, PETSC_ERR_SUP, "PetscReal is not 8 bytes");
    for (PetscInt j = 0; j < n; j++) t[j] = pid[perm[j]];
    PetscCall(PetscArraycpy(pid, t, n));
  }
  PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
  PetscCall(DMSwarmGetField(pic->sw, DMSwarmField_rank, NULL, NULL, (void **)&rank));
  for (PetscInt j = 0; j < n; j++) rank[j] = r;
  PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmField_rank, NULL, NULL, (void **)&rank));
  PetscCall(PetscFree4(perm, tmp, key, start));
  pic->nsort++;
  PetscCall(PetscLogEventEnd(PIC_Sort, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

/* A registered interpolation kernel: the face velocities of the step, contiguous (faces
   xs-3/2 ... xs+xm+1/2), then one call for the velocities of all n local particles */
static PetscErrorCode ExternalVelocities(PIC pic, PetscInt n, PICFields *f)
{
  PetscFunctionBegin;
  for (PetscInt l = -1; l < pic->gxm; l++) pic->faces[l + 1] = pic->coef[l].face;
  if (n > pic->nvbuf) {
    PetscCall(PetscFree(pic->vbuf));
    pic->nvbuf = PetscMax(n + n / 10, 2 * pic->nvbuf);
    PetscCall(PetscMalloc1(pic->nvbuf, &pic->vbuf));
  }
  if (n) PetscCall((*pic->interp.fn)(pic, n, f->x, pic->vbuf, pic->interp.ctx));
  PetscFunctionReturn(0);
}

/* The instantiation of the particle pass for the interpolation and scheme (a registered kernel's
   velocities are in pic->vbuf already), on a uniform or a non-uniform grid (nonu constant) */
static PIC_ALWAYS_INLINE PetscInt KernelOfGrid(PIC pic, PetscReal tau, PetscInt n, PICFields *f, PetscReal *A, PetscReal *Em, PICLeaving *out, const PetscBool nonu)
{
  if (pic->interp.kind == PIC_KERNEL_LINEAR) return f->rho ? ParticleKernel(pic, tau, n, f, A, Em, out, PETSC_FALSE, PETSC_TRUE, NULL, nonu) : ParticleKernel(pic, tau, n, f, A, Em, out, PETSC_FALSE, PETSC_FALSE, NULL, nonu);
  if (pic->interp.kind == PIC_KERNEL_QUADRATIC) return f->rho ? ParticleKernel(pic, tau, n, f, A, Em, out, PETSC_TRUE, PETSC_TRUE, NULL, nonu) : ParticleKernel(pic, tau, n, f, A, Em, out, PETSC_TRUE, PETSC_FALSE, NULL, nonu);
  return f->rho ? ParticleKernel(pic, tau, n, f, A, Em, out, PETSC_FALSE, PETSC_TRUE, pic->vbuf, nonu) : ParticleKernel(pic, tau, n, f, A, Em, out, PETSC_FALSE, PETSC_FALSE, pic->vbuf, nonu);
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
  PetscInt   n, nleave, nflag = 0;
  PetscReal *A, *Em;
  const PetscInt gxs = pic->gxs;

  PetscFunctionBegin;
  PetscCall(PetscLogStagePush(PIC_StageParticles));
  PetscCall(PetscLogEventBegin(PIC_Particles, 0, 0, 0, 0));
  PetscCall(DMSwarmGetLocalSize(pic->sw, &n));
  PetscCall(PICParticlesGetFields(pic, &f));
  for (PetscInt i = pic->xs; i < pic->xs + pic->xm; i++) nflag += pic->cflag[i - gxs];
  if (nflag) {
    const PetscReal *sg;
    for (PetscInt k = 0, g = 0; k < n; k++) {
      const PetscInt l = (g = PICCellOfGridNear(pic, f.x[k], g)) - gxs;
      if (pic->cflag[l]) pic->cs[l] += f.m[k] * PetscMax(f.e[k] + pic->coef[l].de, 0.0);
    }
    PetscCall(VecGetArrayRead(pic->state, &sg));
    for (PetscInt i = pic->xs; i < pic->xs + pic->xm; i++) {
      const PetscInt l = i - gxs;
      if (!pic->cflag[l]) continue;
      {
        const PetscReal e1 = pic->coef[l].b, Q = sg[(i - pic->xs) * PIC_NF + PIC_F_M] * e1;
        pic->coef[l].a = pic->cs[l] > 0 ? Q / pic->cs[l] : 0.0;
        pic->coef[l].b = pic->cs[l] > 0 ? 0.0 : e1;
      }
    }
    PetscCall(VecRestoreArrayRead(pic->state, &sg));
    pic->nfloor += nflag;
  }
  PetscCall(VecSet(pic->lacc, 0.0));
  PetscCall(VecSet(pic->lemin, PETSC_MAX_REAL));
  PetscCall(VecGetArray(pic->lacc, &A));
  PetscCall(VecGetArray(pic->lemin, &Em));
  /* the kernel is chosen once per pass: the built-in interpolations are instantiations of the
     fused loop; a registered one fills the velocities of all particles first, in one call */
  if (pic->interp.kind == PIC_KERNEL_ARRAY) PetscCall(ExternalVelocities(pic, n, &f));
  if (pic->uniform) nleave = KernelOfGrid(pic, tau, n, &f, A, Em, &out, PETSC_FALSE);
  else nleave = KernelOfGrid(pic, tau, n, &f, A, Em, &out, PETSC_TRUE);
  PetscCheck(nleave >= 0, PETSC_COMM_SELF, PETSC_ERR_PLIB, "particle %" PetscInt_FMT " moved more than one cell in one step (dt %g): the CFL bound was violated", -1 - nleave, (double)tau);
  if (f.rho && !pic->eos.stiffened) PetscCall(DepositParticlePressures(pic, n, &f, A));
  pic->particlesteps += n;
  /* the open ends: work through the end faces, particles that left, particles that enter */
  for (PetscInt side = 0; side < 2; side++) {
    NeumaierAdd(&pic->inenergy[side], &pic->inenergyc[side], pic->bwork[side] - out.e[side]);
    NeumaierAdd(&pic->inmass[side], &pic->inmassc[side], -out.m[side]);
  }
  if (out.overflow) {
    /* the list was too short: collect the particles that left again (they stay outside the
       domain until removed), in a longer list */
    PetscCall(PetscFree(pic->removed));
    pic->nremovedmax = 2 * out.n;
    PetscCall(PetscMalloc1(pic->nremovedmax, &pic->removed));
    out.n = 0;
    for (PetscInt k = 0; k < n; k++)
      if (f.x[k] < pic->xmin || f.x[k] > pic->xmax) pic->removed[out.n++] = k;
  }
  if (pic->nnbr) {
    if (nleave > pic->nleaversmax) {
      /* the list was too short: collect the leavers again, in a longer list */
      PetscCall(PetscFree(pic->leavers));
      pic->nleaversmax = 2 * nleave;
      PetscCall(PetscMalloc1(pic->nleaversmax, &pic->leavers));
      nleave = 0;
      for (PetscInt k = 0; k < n; k++) {
        const PetscInt c = PICCellOfGrid(pic, f.x[k]);
        if (f.x[k] >= pic->xmin && f.x[k] <= pic->xmax && (c < pic->xs || c >= pic->xs + pic->xm)) pic->leavers[nleave++] = k;
      }
    }
    /* the migration: the exchange, the removal of what left, the arrivals */
    PetscCall(PetscLogStagePush(PIC_StageMigrate));
    PetscCall(PetscLogEventBegin(PIC_Migrate, 0, 0, 0, 0));
    PetscCall(PICExchange(pic, &f, nleave));
  } else nleave = 0;
  PetscCall(PICParticlesRestoreFields(pic, &f));
  /* the particles that left the domain and those sent away out, what arrived in */
  {
    PetscInt nin = 0, first;
    for (PetscInt q = 0; q < pic->nnbr; q++) nin += pic->nrecv[q];
    PetscCall(PICParticlesCompact(pic, out.n, pic->removed, nleave, pic->leavers, nin, &first));
    if (pic->nnbr) {
      PetscCall(PICUnpack(pic, first));
      PetscCall(PetscLogEventEnd(PIC_Migrate, 0, 0, 0, 0));
      PetscCall(PetscLogStagePop());
    }
  }
  PetscCall(InflowParticles(pic, tau, A, Em));
  PetscCall(VecRestoreArray(pic->lacc, &A));
  PetscCall(VecRestoreArray(pic->lemin, &Em));
  /* Sorted particles change source cell once per gas cell and destination run about once per
     cell; what the pass met beyond that is the disorder that the exchange and the open ends
     left. Sort again when it costs more per step than a sort amortised over about 1/threshold
     steps would. The decision depends on this step's order only (no history), so that a
     restart from a checkpoint takes it at the same steps. */
  pic->nsrcruns += out.nsrc;
  pic->ndstruns += out.ndst;
  if (pic->sortthreshold > 0) {
    const PetscInt excess = out.nsrc + out.ndst - 2 * (pic->xm + 2);
    PetscInt       nn;
    PetscCall(DMSwarmGetLocalSize(pic->sw, &nn));
    if (excess > 0 && (PetscReal)excess >= pic->sortthreshold * (PetscReal)nn) {
      PetscCall(PetscInfo(pic, "sorting %" PetscInt_FMT " particles: %" PetscInt_FMT " source and %" PetscInt_FMT " destination runs in %" PetscInt_FMT " cells\n", nn, out.nsrc, out.ndst, pic->xm));
      PetscCall(PICParticlesSort(pic));
    }
  }
  PetscCall(PetscLogEventEnd(PIC_Particles, 0, 0, 0, 0));
  PetscCall(PetscLogStagePop());
  PetscFunctionReturn(0);
}

/* Total mass sum m_k and total energy sum m_k (e_k + u_k^2/2) over all particles. Collective. */
PetscErrorCode PICParticlesTotals(PIC pic, PetscReal *mass, PetscReal *energy)
{
  PICFields   f;
  PetscInt    n;
  PetscReal   loc[4] = {0, 0, 0, 0}, *all;
  PetscMPIInt size;
  MPI_Comm    comm = PetscObjectComm((PetscObject)pic);

  PetscFunctionBegin;
  PetscCall(DMSwarmGetLocalSize(pic->sw, &n));
  PetscCall(PICParticlesGetFields(pic, &f));
  for (PetscInt k = 0; k < n; k++) {
    NeumaierAdd(&loc[0], &loc[1], f.m[k]);
    NeumaierAdd(&loc[2], &loc[3], f.m[k] * (f.e[k] + 0.5 * f.u[k] * f.u[k]));
  }
  PetscCall(PICParticlesRestoreFields(pic, &f));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCall(PetscMalloc1(4 * size, &all));
  PetscCallMPI(MPI_Allgather(loc, 4, MPIU_REAL, all, 4, MPIU_REAL, comm));
  {
    PetscReal ms = 0, mc = 0, es = 0, ec = 0;
    for (PetscMPIInt r = 0; r < size; r++) {
      NeumaierAdd(&ms, &mc, all[4 * r]);
      NeumaierAdd(&ms, &mc, all[4 * r + 1]);
      NeumaierAdd(&es, &ec, all[4 * r + 2]);
      NeumaierAdd(&es, &ec, all[4 * r + 3]);
    }
    if (mass) *mass = ms + mc;
    if (energy) *energy = es + ec;
  }
  PetscCall(PetscFree(all));
  PetscFunctionReturn(0);
}

/* Sorts the local particles (PICParticlesSort()) unless their positions already increase.
   Not collective. */
PetscErrorCode PICParticlesSortIfNeeded(PIC pic)
{
  PetscInt   n;
  PetscReal *x;
  PetscBool  sorted = PETSC_TRUE;

  PetscFunctionBegin;
  PetscCall(DMSwarmGetLocalSize(pic->sw, &n));
  PetscCall(DMSwarmGetField(pic->sw, DMSwarmPICField_coor, NULL, NULL, (void **)&x));
  for (PetscInt k = 1; k < n && sorted; k++) sorted = (PetscBool)(x[k - 1] <= x[k]);
  PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmPICField_coor, NULL, NULL, (void **)&x));
  if (!sorted) PetscCall(PICParticlesSort(pic));
  PetscFunctionReturn(0);
}

/*
   PICParticlesResample - keeps the particles per cell within [-pic_ppc_min, -pic_ppc_max]:
   on a non-uniform or adaptive grid the particles follow the mass, so a small cell holds few of
   them and its cell values are noisy; a cell the gas has piled into holds many.

   Split: each particle of a cell with fewer than ppc_min particles becomes 2^d equal pieces
   (the smallest d that reaches ppc_min) with its velocity, energy and density, spread evenly
   and symmetrically about its position over the room to its neighbours' midpoints (inside its
   cell, in order). Mass m/2^d is exact in binary, so mass, momentum and energy of the cell are
   unchanged to the last bit, and so is every deposit sum.
   Merge: in a cell with more than ppc_max particles, neighbouring pairs (evenly spread over the
   cell) become one particle at their centre of mass with m = m1 + m2, the momentum m u =
   m1 u1 + m2 u2 and the energy m (e + u^2/2) = sum m_i (e_i + u_i^2/2), i.e.
   e = (m1 e1 + m2 e2)/m + m1 m2 (u1 - u2)^2 / (2 m^2) >= 0, and the volume m/rho = m1/rho1 +
   m2/rho2 (individual densities): conserved to round-off.

   The particles are sorted first if they are not. *did says whether any rank changed any.
   Collective.
*/
PetscErrorCode PICParticlesResample(PIC pic, PetscBool *did)
{
  MPI_Comm       comm = PetscObjectComm((PetscObject)pic);
  const PetscInt pmin = pic->ppcmin, pmax = pic->ppcmax, xs = pic->xs, xm = pic->xm;
  PetscInt       nnew = 0, *start, nwork = 0, ncmax = 0;
  PetscInt64     cnt[2] = {0, 0}, gcnt[2], *count;
  PetscMPIInt    rank;

  PetscFunctionBegin;
  *did = PETSC_FALSE;
  PetscCall(PetscLogEventBegin(PIC_Resample, 0, 0, 0, 0));
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCall(PICParticlesSortIfNeeded(pic));
  /* the first particle of each owned cell (sorted: the cells in order), the new count */
  PetscCall(PetscMalloc2(xm + 1, &start, xm, &count));
  PetscCall(PICParticlesCountPerCell(pic, count));
  start[0] = 0;
  for (PetscInt c = 0; c < xm; c++) {
    const PetscInt nc = (PetscInt)count[c];
    PetscInt       mult = 1, merges = 0;
    start[c + 1] = start[c] + nc;
    if (nc > 0 && nc < pmin)
      while (nc * mult < pmin) mult *= 2;
    if (pmax && nc > pmax)
      for (PetscInt t = nc; t > pmax;) {
        const PetscInt q = PetscMin(t - pmax, t / 2);
        merges += q;
        t -= q;
      }
    if (mult > 1 || merges) nwork++;
    nnew += nc * mult - merges;
    ncmax = PetscMax(ncmax, nc);
  }
  if (nwork) {
    /* room for nnew, and for a merged cell's particles before its merges */
    const PetscInt na = nnew + ncmax;
    PICFields      f, d;
    PetscInt64    *pid, *dpid;
    PetscReal     *drho;
    PetscInt       o = 0, *rk;
    PetscCall(PICParticlesGetFields(pic, &f));
    PetscCall(PetscMalloc6(na, &d.x, na, &d.m, na, &d.u, na, &d.e, f.rho ? na : 0, &drho, na, &dpid));
    d.rho = f.rho ? drho : NULL;
    PetscCall(DMSwarmGetField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
    for (PetscInt c = 0; c < xm; c++) {
      const PetscInt  k0 = start[c], k1 = start[c + 1], nc = k1 - k0;
      const PetscReal a = PICFace(pic, xs + c), b = PICFace(pic, xs + c + 1);
      PetscInt        mult = 1;
      if (nc > 0 && nc < pmin)
        while (nc * mult < pmin) mult *= 2;
      if (mult > 1) {
        const PetscReal frac = 1.0 / mult; /* exact: a power of two */
        for (PetscInt k = k0; k < k1; k++) {
          const PetscReal lk = k > k0 ? 0.5 * (f.x[k - 1] + f.x[k]) : a, rr = k + 1 < k1 ? 0.5 * (f.x[k] + f.x[k + 1]) : b;
          const PetscReal r  = PetscMax(PetscMin(f.x[k] - lk, rr - f.x[k]), 0.0);
          for (PetscInt j = 0; j < mult; j++, o++) {
            PICParticleCopy(&f, pid, k, &d, dpid, o);
            d.m[o] = f.m[k] * frac;
            /* evenly in [x - r, x + r], inside the cell; a piece that round-off puts in
               another cell stays at x */
            d.x[o] = f.x[k] - r + (j + 0.5) * (2 * r * frac);
            if (PICCellOfGrid(pic, d.x[o]) != xs + c) d.x[o] = f.x[k];
          }
        }
        cnt[0] += nc;
        continue;
      }
      for (PetscInt k = k0; k < k1; k++) PICParticleCopy(&f, pid, k, &d, dpid, o + k - k0);
      if (pmax && nc > pmax) {
        /* merges in passes of at most one per pair, pairs spread evenly over the cell, in place */
        PetscInt t = nc;
        while (t > pmax) {
          const PetscInt q = PetscMin(t - pmax, t / 2), pairs = t / 2;
          PetscInt       w = o, next = 0, done = 0;
          for (PetscInt i = 0; i < pairs; i++) {
            /* pair i = particles o + 2i, o + 2i + 1, merged if it is the next of the q chosen */
            const PetscInt p0 = o + 2 * i, p1 = p0 + 1;
            if (done < q && i == next) {
              const PetscReal m1 = d.m[p0], m2 = d.m[p1], mt = m1 + m2, du = d.u[p0] - d.u[p1];
              const PetscReal xm1 = (m1 * d.x[p0] + m2 * d.x[p1]) / mt;
              d.x[w] = PetscMin(PetscMax(xm1, d.x[p0]), d.x[p1]);
              d.u[w] = (m1 * d.u[p0] + m2 * d.u[p1]) / mt;
              d.e[w] = (m1 * d.e[p0] + m2 * d.e[p1]) / mt + 0.5 * (m1 / mt) * (m2 / mt) * du * du;
              if (d.rho) d.rho[w] = mt / (m1 / d.rho[p0] + m2 / d.rho[p1]);
              d.m[w]  = mt;
              dpid[w] = dpid[p0];
              w++;
              done++;
              next = (done * pairs) / q;
            } else
              for (PetscInt pp = p0; pp <= p1; pp++, w++) PICParticleCopy(&d, dpid, pp, &d, dpid, w);
          }
          if (t % 2) PICParticleCopy(&d, dpid, o + t - 1, &d, dpid, w++); /* the odd last one */
          cnt[1] += q;
          t -= q;
          PetscCheck(w - o == t, PETSC_COMM_SELF, PETSC_ERR_PLIB, "merge left %" PetscInt_FMT " particles, expected %" PetscInt_FMT, w - o, t);
        }
        o += t;
      } else o += nc;
    }
    PetscCheck(o == nnew, PETSC_COMM_SELF, PETSC_ERR_PLIB, "resampling made %" PetscInt_FMT " particles, expected %" PetscInt_FMT, o, nnew);
    PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
    PetscCall(PICParticlesRestoreFields(pic, &f));
    PetscCall(DMSwarmSetLocalSizes(pic->sw, nnew, SwarmBuffer(pic)));
    PetscCall(PICParticlesGetFields(pic, &f));
    PetscCall(DMSwarmGetField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
    for (PetscInt k = 0; k < nnew; k++) PICParticleCopy(&d, dpid, k, &f, pid, k);
    PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
    PetscCall(PICParticlesRestoreFields(pic, &f));
    PetscCall(DMSwarmGetField(pic->sw, DMSwarmField_rank, NULL, NULL, (void **)&rk));
    for (PetscInt k = 0; k < nnew; k++) rk[k] = rank;
    PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmField_rank, NULL, NULL, (void **)&rk));
    PetscCall(PetscFree6(d.x, d.m, d.u, d.e, drho, dpid));
  }
  PetscCall(PetscFree2(start, count));
  PetscCall(MPIU_Allreduce(cnt, gcnt, 2, MPIU_INT64, MPI_SUM, comm));
  pic->nsplit += gcnt[0];
  pic->nmerge += gcnt[1];
  *did = (PetscBool)(gcnt[0] + gcnt[1] > 0);
  PetscCall(PetscLogEventEnd(PIC_Resample, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

/* Particles per owned cell (see picimpl.h), counted in runs of one cell: the particles are
   sorted by cell, mostly, and an increment of the same counter in memory per particle would be
   a chain of dependent stores and loads. Not collective. */
PetscErrorCode PICParticlesCountPerCell(PIC pic, PetscInt64 cnt[])
{
  const PetscInt xs = pic->xs, xm = pic->xm;
  PetscInt       n, cc = -1;
  PetscInt64     run = 0;
  PetscReal     *x;

  PetscFunctionBegin;
  PetscCall(PetscArrayzero(cnt, xm));
  PetscCall(DMSwarmGetLocalSize(pic->sw, &n));
  PetscCall(DMSwarmGetField(pic->sw, DMSwarmPICField_coor, NULL, NULL, (void **)&x));
  for (PetscInt k = 0, g = 0; k < n; k++) {
    const PetscInt c = (g = PICCellOfGridNear(pic, x[k], g)) - xs;
    if (c != cc) {
      PetscCheck(c >= 0 && c < xm, PETSC_COMM_SELF, PETSC_ERR_PLIB, "particle %" PetscInt_FMT " at x = %g is not in a cell of this rank", k, (double)x[k]);
      if (cc >= 0) cnt[cc] += run;
      cc  = c;
      run = 0;
    }
    run++;
  }
  if (cc >= 0) cnt[cc] += run;
  PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmPICField_coor, NULL, NULL, (void **)&x));
  PetscFunctionReturn(0);
}

/* The particle schemes' set-up: the swarm, the first deposit and cell state */
PetscErrorCode PICParticleSchemeSetUp(PIC pic)
{
  PetscFunctionBegin;
  PetscCall(PICParticlesCreate(pic));
  PetscCall(PICParticlesDeposit(pic));
  PetscCall(PICStateFromAccumulators(pic));
  PetscFunctionReturn(0);
}

/* The particle schemes' completion of a step: the particle pass (with the deposit for the
   next step inside it), the sum of the ghost deposits, the new cell state */
PetscErrorCode PICParticleSchemeFinish(PIC pic, PetscReal tau)
{
  PetscFunctionBegin;
  PetscCall(PICParticleStage(pic, tau));
  PetscCall(PetscLogStagePush(PIC_StageDeposit));
  PetscCall(PICParticlesReduce(pic));
  PetscCall(PetscLogStagePop());
  PetscCall(PICStateFromAccumulators(pic));
  PetscFunctionReturn(0);
}

/*@
   PICSchemeSetParticleMethod - makes the scheme the particle-in-cell method (what the built-in
   classic and individual schemes are): the Eulerian stage (6)-(10) on the grid, then one fused
   pass over the particles (17), (18), (25), the move and the deposit (19)-(22); called by a
   scheme's create routine

   Logically Collective

   Input Parameters:
+  pic - the object
-  individual - PETSC_TRUE: particles carry their own density (25) and the cell pressure is the
                mass average of the particle pressures (21); PETSC_FALSE: p_i = p(rho_i, e_i)

   Level: advanced

.seealso: PICSchemeRegister(), PICSetSchemeType()
@*/
PetscErrorCode PICSchemeSetParticleMethod(PIC pic, PetscBool individual)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  pic->scheme.ops.particles  = PETSC_TRUE;
  pic->scheme.ops.individual = individual;
  pic->scheme.ops.setup      = PICParticleSchemeSetUp;
  pic->scheme.ops.trystep    = PICEulerStage;
  pic->scheme.ops.finish     = PICParticleSchemeFinish;
  pic->scheme.ops.totals     = PICParticlesTotals;
  PetscFunctionReturn(0);
}
