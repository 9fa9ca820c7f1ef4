/*
   The staggered Lagrangian scheme (-pic_scheme lagrange), the reference ("etalon") against
   which the paper measures the PIC runs: a Samarskii-Popov scheme on a grid that moves with
   the gas, no particles.

   Zones are the DMDA cells at t = 0 and keep their owner for ever (no migration): zone i has
   a fixed mass m_i, a specific internal energy e_i and its right node i+1/2 (position X and
   velocity v). With D_i = v_{i+1/2} - v_{i-1/2}, rho_i = m_i / (X_{i+1/2} - X_{i-1/2}),
   p = (gamma - 1) rho e, c = sqrt(gamma p / rho) and the PIC scheme's viscosity (13)-(15)
   w = 0.5 nu rho c (|D| - D) + 0.5 mu rho |D| (|D| - D), P = p + w, one step with tau is

     v^{n+1}_{i+1/2} = v^n_{i+1/2} - tau (P*_{i+1} - P*_i) / M_{i+1/2},  M_{i+1/2} = (m_i + m_{i+1})/2
     vbar = (v^n + v^{n+1}) / 2,   X^{n+1} = X^n + tau vbar
     e^{n+1}_i = e^n_i - tau P*_i (vbar_{i+1/2} - vbar_{i-1/2}) / m_i

   Summation by parts makes sum m_i e_i + sum M v^2/2 change only by the work done at the open
   ends (BoundaryWork(); none at a wall or with periodic ends), for any P* used in both
   equations, so the energy is exact to round-off.

   P* = P^n (-pic_lagrange_predictor 0) is the one-stage scheme. It is linearly unstable for
   sound waves: for a mode of frequency omega its amplification matrix has determinant
   1 + (tau omega)^2 / 2 > 1, and only the viscosity (active in compression only) holds it
   back. The default P* = P^{n+1/2} (predictor-corrector, as in compatible Lagrangian hydro) is
   evaluated at X^n + tau/2 v^n, e^n - tau/2 P^n D^n / m (the viscosity with D^n); its
   amplification matrix has determinant 1 and is stable for tau omega <= 2, i.e. tau <= h/c.
   It costs one more ghost exchange per step.

   Parallel: each rank owns the zones of its DMDA cells; the left node of its first zone is the
   right node of the neighbour's last zone, whose update it repeats from the ghost zone with
   the same operations, so every rank count gives bit-identical zones. One ghost exchange per
   stage (all zone fields in one DMDA vector of dof LF_N).

   Boundaries (non-periodic ends have a ghost zone filled by FillGhosts()):
     wall     the boundary node has v = 0 always
     outflow  a massless ghost with the characteristic pressure (non-reflecting), see Ghost()
     inflow   the ghost zone has the inflow state; the node has mass rho_in h/2 + m_0/2
     periodic the DMDA is periodic; node -1/2 is node N-1/2 shifted by the length
   The left boundary node (not the right node of an owned zone) is kept by rank 0. Zones are
   never created or removed: nodes and zones may leave [xmin, xmax] through an open end (the
   remap counts what lies inside, the totals count every zone); an inflow end is right only
   while the gas between it and its end node keeps the inflow state (no wave has reached the
   end), and an outflow end through which the gas flows in leaves empty cells behind.

   Several materials (-pic_materials): each zone is of one material, with its own stiffened-gas
   EOS in the step, the ghosts, the remap and the output (lagrange_materials.c); a run of one gas
   takes the paths of the object's EOS as before, bit for bit.
*/
#include "lagrangeimpl.h"

/* P = p + w and the signal speed of the viscosity s of n zones from their density, specific
   energy and velocity jump: one pass of the equation of state and one of the viscosity (the
   built-in ones inline, registered ones as one call each). Zones with rho <= 0 get P = 0. With
   several materials (mat, the zones' materials, not NULL) each zone's p and c are its own
   material's stiffened gas, in a loop of their own. */
static PetscErrorCode ZoneStates(PIC pic, PICLag *lag, PetscInt n, const PetscInt *mat, const PetscReal *rho, const PetscReal *e, const PetscReal *D, PetscReal *P, PetscReal *c, PetscReal *s)
{
  PetscFunctionBegin;
  if (mat) PICLagrangeMaterialStates(pic, n, mat, rho, e, lag->zp, c);
  else {
    PetscCall(PICEOSPressureStrided(pic, n, 1, rho, e, lag->zp));
    PetscCall(PICEOSSoundSpeedStrided(pic, n, 1, rho, lag->zp, c));
  }
  PetscCall(PICViscosityStrided(pic, n, 1, rho, c, 1, D, lag->zw, s));
  for (PetscInt i = 0; i < n; i++) P[i] = lag->zp[i] + lag->zw[i];
  PetscFunctionReturn(0);
}

/*
   Ghost zone beyond the end side (0 left, 1 right) from the boundary zone s of material ms
   (several materials; 0 with one gas), whose velocity jump is D (its nodes are the end node,
   velocity vb, and its inner node); dx is its width.

   wall     copies the zone, only so that nothing is undefined: the wall node never moves
   inflow   the inflow state, with the viscosity of the jump between the inflow velocity and
            the end node (with materials the inflow state's energy and sound speed are those of
            the scene's material at the end, PICSetUp())
   outflow  a massless ghost whose pressure is the characteristic (non-reflecting) pressure at
            the end node: the incoming Riemann invariant p -+ rho c u is taken constant across
            the boundary zone's outer half, P_b = P_0 + rho_0 c_0 (u_0 - v_b) at the left,
            P_b = P_0 + rho_0 c_0 (v_b - u_0) at the right, u_0 the zone's velocity; both read
            P_b = P_0 + rho_0 c_0 D_0 / 2. The end node then has the zone's half mass and
            relaxes towards the velocity of the zone's inner node at the rate c/dx, and an
            outgoing wave passes. (A copy of the boundary zone, P_ghost = P_0, would leave the
            end node at its initial velocity for ever: a wall for a gas initially at rest.)
*/
static PetscErrorCode Ghost(PIC pic, PetscInt side, PetscReal *g, const PetscReal *s, PetscInt ms, PetscReal vb, PetscReal D, PetscReal dx)
{
  PICLag *lag = (PICLag *)pic->scheme.data;

  PetscFunctionBegin;
  if (pic->bc[side] == PIC_BC_INFLOW) {
    const PetscReal rho = pic->inflow[side][0], u = pic->inflow[side][1], p = pic->inflow[side][2];
    const PetscReal c = pic->inflowc[side], Dg = side ? u - vb : vb - u;
    PetscReal       w, sg;
    PetscCall(PICViscosityStrided(pic, 1, 1, &rho, &c, 1, &Dg, &w, &sg));
    g[LF_M] = rho * pic->hw[side ? pic->cells : -1];
    g[LF_E] = pic->inflowe[side];
    g[LF_P] = g[LF_PH] = p + w;
  } else if (pic->bc[side] == PIC_BC_OUTFLOW) {
    const PetscReal rho = s[LF_M] / dx;
    PetscReal       c;
    if (lag->zmat) PICLagrangeMaterialSoundSpeedOfEnergy(pic, ms, rho, s[LF_E], &c);
    else PetscCall(PICEOSSoundSpeedOfEnergy(pic, 1, &rho, &s[LF_E], &c));
    g[LF_M]  = 0;
    g[LF_E]  = s[LF_E];
    g[LF_P]  = s[LF_P] + 0.5 * rho * c * D;
    g[LF_PH] = s[LF_PH] + 0.5 * rho * c * D;
  } else {
    g[LF_M]  = s[LF_M];
    g[LF_E]  = s[LF_E];
    g[LF_P]  = s[LF_P];
    g[LF_PH] = s[LF_PH];
  }
  PetscFunctionReturn(0);
}

/* The ghost zones after a ghost exchange: boundary ghosts, or the periodic shift of the left
   ghost's node (it is node N-1/2, one length to the right). */
static PetscErrorCode FillGhosts(PIC pic, PICLag *lag, PetscReal *l)
{
  const PetscInt gxs = pic->gxs, N = lag->N;

  PetscFunctionBegin;
  if (lag->periodic) {
    if (pic->xs == 0) LL(-1, LF_X) -= lag->len;
    if (pic->xs + pic->xm == N) LL(N, LF_X) += lag->len;
    PetscFunctionReturn(0);
  }
  if (pic->xs == 0) {
    LL(-1, LF_X) = lag->XL;
    LL(-1, LF_V) = lag->VL;
    PetscCall(Ghost(pic, 0, &LL(-1, 0), &LL(0, 0), lag->zmat ? lag->zmat[0 - gxs] : 0, lag->VL, LL(0, LF_V) - lag->VL, LL(0, LF_X) - lag->XL));
  }
  if (pic->xs + pic->xm == N) {
    LL(N, LF_X) = LL(N - 1, LF_X); /* not used: the ghost's right node is outside */
    LL(N, LF_V) = LL(N - 1, LF_V);
    PetscCall(Ghost(pic, 1, &LL(N, 0), &LL(N - 1, 0), lag->zmat ? lag->zmat[N - 1 - gxs] : 0, LL(N - 1, LF_V), LL(N - 1, LF_V) - LL(N - 2, LF_V), LL(N - 1, LF_X) - LL(N - 2, LF_X)));
  }
  PetscFunctionReturn(0);
}

/* Ghost exchange of the zone state and the ghost zones */
PetscErrorCode PICLagrangeZonesToLocal(PIC pic, PICLag *lag)
{
  PetscReal *l;

  PetscFunctionBegin;
  PetscCall(VecGetArray(lag->L, &l));
  PetscCall(PICGhostExchange(pic, l, LF_N, PIC_GHOST_INSERT));
  PetscCall(FillGhosts(pic, lag, l));
  PetscCall(VecRestoreArray(lag->L, &l));
  PetscFunctionReturn(0);
}

/* P = p + w of the owned zones into g (the owned part of G) from the node positions X and
   velocities v (index j - xs + 1 for node j+1/2) and the energies in g; *dtcfl = the local CFL
   bound: the PIC's (11) with the zone width and the viscous signal speed, without the flow speed
   |u|: a zone moves with the gas, so only the sound and the viscous diffusion cross it (the
   predictor-corrector is stable for tau <= h/c in the zone's frame; docs/method.md). */
static PetscErrorCode ZonePressure(PIC pic, PICLag *lag, const PetscReal *X, const PetscReal *v, PetscReal *g, PetscReal *dtcfl)
{
  const PetscInt xm = pic->xm;
  PetscReal      dt = PETSC_MAX_REAL, *P = lag->zp + xm; /* zp has room for 2 xm */

  PetscFunctionBegin;
  for (PetscInt k = 1; k <= xm; k++) {
    const PetscReal *z = g + (k - 1) * LF_N;
    lag->zr[k - 1]     = z[LF_M] / (X[k] - X[k - 1]);
    lag->ze[k - 1]     = z[LF_E];
    lag->zD[k - 1]     = v[k] - v[k - 1];
  }
  PetscCall(ZoneStates(pic, lag, xm, lag->zmat ? lag->zmat + (pic->xs - pic->gxs) : NULL, lag->zr, lag->ze, lag->zD, P, lag->zc, lag->zs));
  for (PetscInt k = 1; k <= xm; k++) {
    PetscReal      *z  = g + (k - 1) * LF_N;
    const PetscReal dx = X[k] - X[k - 1], D = lag->zD[k - 1], c = lag->zc[k - 1];
    const PetscReal visc = D < 0 ? lag->zs[k - 1] : 0.0;
    const PetscReal sp   = c + visc;
    z[LF_P]              = P[k - 1];
    if (sp > 0) dt = PetscMin(dt, pic->cfl * dx / sp);
  }
  *dtcfl = dt;
  PetscFunctionReturn(0);
}

/*
   Zones from the scene: NS sub-samples per zone at the midpoints of equal sub-intervals;
   m_i = integral of rho, e_i = (integral of rho e) / m_i. The node velocity is the
   mass-weighted average of u over the node's dual cell (right half of zone i and left half of
   zone i+1): a uniform velocity stays exactly uniform, and the nodal momentum equals the
   sampled momentum to the accuracy of the quadrature. A wall node has v = 0; an outflow or
   inflow end node the average over the half zone inside. Zones without mass are refused: the
   scheme needs gas everywhere. With several materials each sample's energy is converted from
   the scene's pressure by the sample's own material (PICSceneInitialState()), and the zone gets
   the material of its centre (PICLagrangeMaterialsSetUp()): with the built-in scenes the
   interfaces lie on zone faces, so that all samples of a zone are of its material.
*/
PetscErrorCode PICLagrangeSetUp(PIC pic)
{
  enum {
    NS = 16
  };
  MPI_Comm    comm = PetscObjectComm((PetscObject)pic);
  PICLag     *lag;
  PetscMPIInt size;
  PetscInt    xs = pic->xs, xm = pic->xm, N = pic->cells, n = NS * (xm + 1), nbad = PETSC_MAX_INT, gbad;
  PetscReal  *xq, *rq, *uq, *eq, *g, *l;

  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  lag           = (PICLag *)pic->scheme.data;
  lag->N        = N;
  lag->len      = pic->xmax - pic->xmin;
  lag->periodic = (PetscBool)(pic->bc[0] == PIC_BC_PERIODIC);

  PetscCall(DMDACreateCompatibleDMDA(pic->da, LF_N, &lag->dal));
  PetscCall(DMDACreateCompatibleDMDA(pic->da, ZF_N, &lag->daz));
  PetscCall(DMCreateGlobalVector(lag->dal, &lag->G));
  PetscCall(DMCreateLocalVector(lag->dal, &lag->L));
  PetscCall(PICVecAliasOwned(lag->G, lag->L, LF_N)); /* G is the owned zones of L: a ghost update exchanges two zones */
  PetscCall(PetscMalloc4(xm + 1, &lag->X1, xm + 1, &lag->v1, xm + 1, &lag->vb, xm, &lag->e1));
  PetscCall(PetscMalloc1(4 * size, &lag->all));
  PetscCall(PetscMalloc7(xm, &lag->zr, xm, &lag->ze, xm, &lag->zD, 2 * xm, &lag->zp, xm, &lag->zc, xm, &lag->zw, xm, &lag->zs));

  /* samples of the owned zones and of the zone after the last one (wrapped when periodic) */
  PetscCall(PetscMalloc4(n, &xq, n, &rq, n, &uq, n, &eq));
  for (PetscInt k = 0; k <= xm; k++) {
    PetscInt z = xs + k;
    if (z == N) z = lag->periodic ? 0 : N - 1;
    for (PetscInt s = 0; s < NS; s++) xq[k * NS + s] = PICCellPoint(pic, z, (s + 0.5) / NS);
  }
  PetscCall(PICSceneInitialState(pic, n, xq, rq, uq, eq, NULL));
  for (PetscInt k = 0; k < n; k++)
    PetscCheck(rq[k] >= 0 && eq[k] >= 0 && !PetscIsInfOrNanReal(uq[k]), PETSC_COMM_SELF, PETSC_ERR_USER_INPUT, "scene '%s' gave an invalid initial state at x = %g (rho %g, u %g, e %g): need rho >= 0, e >= 0, finite u", pic->scene.name, (double)xq[k],
               (double)rq[k], (double)uq[k], (double)eq[k]);

  PetscCall(VecGetArray(lag->G, &g));
  for (PetscInt k = 0; k < xm; k++) {
    const PetscInt   i = xs + k;
    const PetscReal *r = rq + k * NS, *u = uq + k * NS, *e = eq + k * NS;
    PetscReal        ms = 0, mes = 0, nm = 0, nmu = 0, *z = g + k * LF_N;
    for (PetscInt s = 0; s < NS; s++) {
      ms += r[s];
      mes += r[s] * e[s];
    }
    /* dual cell of the right node: right half of this zone, left half of the next */
    for (PetscInt s = NS / 2; s < NS; s++) {
      nm += r[s];
      nmu += r[s] * u[s];
    }
    if (i < N - 1 || lag->periodic)
      for (PetscInt s = 0; s < NS / 2; s++) {
        nm += r[NS + s];
        nmu += r[NS + s] * u[NS + s];
      }
    if (!(ms > 0) && nbad == PETSC_MAX_INT) nbad = i;
    z[LF_M]  = ms * pic->hw[i] / NS;
    z[LF_E]  = ms > 0 ? mes / ms : 0.0;
    z[LF_X]  = PICFace(pic, i + 1);
    z[LF_V]  = (i == N - 1 && pic->bc[1] == PIC_BC_WALL) || !(nm > 0) ? 0.0 : nmu / nm;
    z[LF_P]  = 0;
    z[LF_PH] = 0;
  }
  if (xs == 0 && !lag->periodic) {
    PetscReal nm = 0, nmu = 0;
    for (PetscInt s = 0; s < NS / 2; s++) {
      nm += rq[s];
      nmu += rq[s] * uq[s];
    }
    lag->XL = pic->xmin;
    lag->VL = pic->bc[0] == PIC_BC_WALL || !(nm > 0) ? 0.0 : nmu / nm;
  }
  PetscCall(VecRestoreArray(lag->G, &g));
  PetscCall(PetscFree4(xq, rq, uq, eq));
  PetscCall(PICLagrangeMaterialsSetUp(pic, lag)); /* the zones' materials, before their first pressure and ghosts */
  PetscCall(MPIU_Allreduce(&nbad, &gbad, 1, MPIU_INT, MPI_MIN, comm));
  PetscCheck(gbad == PETSC_MAX_INT, comm, PETSC_ERR_USER_INPUT, "-pic_scheme lagrange needs gas everywhere: zone %" PetscInt_FMT " [%g, %g] of scene '%s' has no mass (vacuum); use -pic_scheme classic or individual", gbad,
             (double)PICFace(pic, gbad), (double)PICFace(pic, gbad + 1), pic->scene.name);

  /* pressure and CFL bound of the initial state: the nodes with the left ghost's node */
  PetscCall(PICLagrangeZonesToLocal(pic, lag));
  {
    const PetscInt gxs = pic->gxs;
    PetscCall(VecGetArray(lag->L, &l));
    for (PetscInt k = 0; k <= xm; k++) {
      lag->X1[k] = LL(xs - 1 + k, LF_X);
      lag->v1[k] = LL(xs - 1 + k, LF_V);
    }
    PetscCall(VecRestoreArray(lag->L, &l));
  }
  PetscCall(VecGetArray(lag->G, &g));
  PetscCall(ZonePressure(pic, lag, lag->X1, lag->v1, g, &pic->dtcfl));
  PetscCall(VecRestoreArray(lag->G, &g));
  PetscCall(PICLagrangeZonesToLocal(pic, lag));
  PetscFunctionReturn(0);
}

/*
   Work done on the gas through the open ends in a step (before the ghost exchange: the local
   vector still holds the P* of the step), added to pic->ends.inenergy on the ranks of the ends.
   With the kinetic energy of the end node counted with the zone's half mass m_0/2 only (see
   PICLagrangeTotals()), the scheme's energy change is exactly tau vbar_b P_b with the node's
   effective pressure P_b = P*_0 - f (P*_0 - P*_ghost), f = m_0 / (m_0 + m_ghost): the ghost's
   pressure for outflow (massless ghost, f = 1), zero work at a wall (vbar_b = 0).
*/
static PetscErrorCode BoundaryWork(PIC pic, PetscReal tau, PetscInt pf)
{
  PICLag          *lag = (PICLag *)pic->scheme.data;
  const PetscInt   xs = pic->xs, xm = pic->xm, gxs = pic->gxs, N = lag->N;
  const PetscReal *l;

  PetscFunctionBegin;
  PetscCall(VecGetArrayRead(lag->L, &l));
  for (PetscInt side = 0; side < 2; side++) {
    const PetscInt b = side ? N - 1 : 0, gh = side ? N : -1; /* boundary zone, ghost zone */
    if (pic->bc[side] == PIC_BC_WALL || (side ? xs + xm != N : xs != 0)) continue;
    {
      const PetscReal P0 = LL(b, pf), Pg = LL(gh, pf), f = LL(b, LF_M) / (LL(b, LF_M) + LL(gh, LF_M));
      const PetscReal vb = lag->vb[side ? xm : 0], W = tau * vb * (P0 - f * (P0 - Pg));
      PICNeumaierAdd(&pic->ends.inenergy[side], &pic->ends.inenergyc[side], side ? -W : W);
    }
  }
  PetscCall(VecRestoreArrayRead(lag->L, &l));
  PetscFunctionReturn(0);
}

/*
   One step with tau (see the top of the file): the predictor's half-step pressures and their
   exchange (unless -pic_lagrange_predictor 0), node velocities and positions, zone energies,
   all into scratch. If a zone would get e < 0 or width <= 0 (at the half step or the end),
   *ok = false on every rank, *bad = the first such zone, and nothing has changed. Otherwise
   commit, the new P = p + w, the CFL bound into pic->dtcfl and one ghost exchange.
*/
PetscErrorCode PICLagrangeStep(PIC pic, PetscReal tau, PetscBool *ok, PetscInt *bad)
{
  PICLag         *lag = (PICLag *)pic->scheme.data;
  const PetscInt  xs = pic->xs, xm = pic->xm, gxs = pic->gxs, N = lag->N;
  const PetscBool wl = (PetscBool)(!lag->periodic && pic->bc[0] == PIC_BC_WALL), wr = (PetscBool)(!lag->periodic && pic->bc[1] == PIC_BC_WALL);
  PetscReal      *l, *g, *X1 = lag->X1, *v1 = lag->v1, *vb = lag->vb, *e1 = lag->e1;
  PetscInt        lbad = PETSC_MAX_INT, gbad, pf = LF_P;

  PetscFunctionBegin;
  PetscCall(PetscLogStagePush(PIC_StageEuler));
  PetscCall(PetscLogEventBegin(PIC_Euler, 0, 0, 0, 0));
  if (lag->predictor) {
    /* P^{n+1/2} at X^n + tau/2 v^n, e^n - tau/2 P^n D^n / m, viscosity with D^n */
    PetscReal *P = lag->zp + xm;
    PetscCall(VecGetArray(lag->L, &l));
    PetscCall(VecGetArray(lag->G, &g));
    for (PetscInt i = xs; i < xs + xm; i++) {
      const PetscReal *z = &LL(i, 0), *zl = &LL(i - 1, 0);
      const PetscReal  D    = z[LF_V] - zl[LF_V];
      const PetscReal  dx   = (z[LF_X] + 0.5 * tau * z[LF_V]) - (zl[LF_X] + 0.5 * tau * zl[LF_V]);
      const PetscReal  e    = z[LF_E] - 0.5 * tau * z[LF_P] * D / z[LF_M];
      const PetscBool  good = (PetscBool)(e >= 0 && dx > 0);
      if (!good && lbad == PETSC_MAX_INT) lbad = i * PIC_BAD_N + (PetscIsInfOrNanReal(e) ? PIC_BAD_ENERGY_NAN : (e >= 0 ? PIC_BAD_DENSITY : PIC_BAD_ENERGY_NEGATIVE));
      lag->zr[i - xs] = good ? z[LF_M] / dx : 0.0; /* a bad zone gets P = 0 (the step fails) */
      lag->ze[i - xs] = good ? e : 0.0;
      lag->zD[i - xs] = D;
    }
    PetscCall(ZoneStates(pic, lag, xm, lag->zmat ? lag->zmat + (xs - gxs) : NULL, lag->zr, lag->ze, lag->zD, P, lag->zc, lag->zs));
    for (PetscInt i = xs; i < xs + xm; i++) g[(i - xs) * LF_N + LF_PH] = P[i - xs];
    PetscCall(VecRestoreArray(lag->G, &g));
    PetscCall(VecRestoreArray(lag->L, &l));
    PetscCall(PICLagrangeZonesToLocal(pic, lag));
    pf = LF_PH;
  }

  PetscCall(VecGetArray(lag->L, &l));
  /* nodes j+1/2, j = xs-1 .. xs+xm-1: the first is the neighbour's (or the boundary node),
     repeated here with the same operations */
  for (PetscInt k = 0; k <= xm; k++) {
    const PetscInt   j = xs - 1 + k;
    const PetscReal *a = &LL(j, 0), *b = &LL(j + 1, 0);
    const PetscReal  v = ((j == -1 && wl) || (j == N - 1 && wr)) ? 0.0 : a[LF_V] - tau * (b[pf] - a[pf]) / (0.5 * (a[LF_M] + b[LF_M]));
    v1[k]              = v;
    vb[k]              = 0.5 * (a[LF_V] + v);
    X1[k]              = a[LF_X] + tau * vb[k];
  }
  for (PetscInt k = 1; k <= xm; k++) {
    const PetscReal *z = &LL(xs - 1 + k, 0);
    e1[k - 1]          = z[LF_E] - tau * z[pf] * (vb[k] - vb[k - 1]) / z[LF_M];
    /* the zone and what failed there in one integer: zone * PIC_BAD_N + PIC_BAD_* */
    if (!(e1[k - 1] >= 0 && X1[k] - X1[k - 1] > 0) && lbad == PETSC_MAX_INT) lbad = (xs - 1 + k) * PIC_BAD_N + (PetscIsInfOrNanReal(e1[k - 1]) ? PIC_BAD_ENERGY_NAN : (e1[k - 1] >= 0 ? PIC_BAD_DENSITY : PIC_BAD_ENERGY_NEGATIVE));
  }
  PetscCall(VecRestoreArray(lag->L, &l));
  PetscCall(MPIU_Allreduce(&lbad, &gbad, 1, MPIU_INT, MPI_MIN, PetscObjectComm((PetscObject)pic)));
  *ok = (PetscBool)(gbad == PETSC_MAX_INT);
  if (bad) *bad = *ok ? -1 : gbad / PIC_BAD_N;
  pic->badwhat = *ok ? 0 : gbad % PIC_BAD_N;
  if (*ok) {
    /* the work through the open ends with this step's P*, before the commit writes the new P
       into the zones (G is the owned part of L) */
    if (!lag->periodic) PetscCall(BoundaryWork(pic, tau, pf));
    PetscCall(VecGetArray(lag->G, &g));
    for (PetscInt k = 1; k <= xm; k++) {
      PetscReal *z = g + (k - 1) * LF_N;
      z[LF_E]      = e1[k - 1];
      z[LF_X]      = X1[k];
      z[LF_V]      = v1[k];
    }
    if (xs == 0 && !lag->periodic) {
      lag->XL = X1[0];
      lag->VL = v1[0];
    }
    PetscCall(ZonePressure(pic, lag, X1, v1, g, &pic->dtcfl));
    PetscCall(VecRestoreArray(lag->G, &g));
    PetscCall(PICLagrangeZonesToLocal(pic, lag));
    pic->diag.particlesteps += xm; /* zone-steps: the summary's rate is zone updates per second */
  }
  PetscCall(PetscLogEventEnd(PIC_Euler, 0, 0, 0, 0));
  PetscCall(PetscLogStagePop());
  PetscFunctionReturn(0);
}

/* First zone z in [0, n) whose right node (plus shift s) is beyond a; n if none */
static PetscInt FirstZone(const PetscReal *A, PetscInt n, PetscReal s, PetscReal a)
{
  PetscInt lo = 0, hi = n;
  while (lo < hi) {
    const PetscInt mid = lo + (hi - lo) / 2;
    if (A[mid * ZF_N + ZF_XR] + s > a) hi = mid;
    else lo = mid + 1;
  }
  return lo;
}

/*
   Conservative remap of the zones onto the grid (its cells [xf_c, xf_{c+1}]) into pic->state: per cell the overlap
   integrals of the zone densities of mass, momentum and internal energy (piecewise constant
   per zone); rho = M/h_c, u = mom/M, e = IE/M, p, c. The zone velocity is (v_{i-1/2} + v_{i+1/2})/2:
   with the staggered partition (each zone gives half its mass to each node) the zone momenta
   then sum exactly to the nodal momentum. The kinetic energy of the velocity differences is
   not added to e (this is output, not a step). Cells that no zone overlaps are zero; an inflow
   end counts the gas between the domain end and its boundary node as inflow gas. With several
   materials the cell also sums each material's mass, length and internal energy: its pressure
   is the volume average of its zones' pressures, its sound speed Wood's, and its fractions go to
   pic->mat.frac (PICLagrangeMaterialCell()).

   Zones travel far from their initial cells, so every rank gathers all zones
   (VecScatterCreateToAll, O(N) memory per rank, created and freed here): this is used only for
   the output and the error evaluation, not by the step.
*/
PetscErrorCode PICLagrangeToGrid(PIC pic)
{
  PICLag          *lag = (PICLag *)pic->scheme.data;
  const PetscInt   xs = pic->xs, xm = pic->xm, gxs = pic->gxs, N = lag->N;
  const PetscReal  len = lag->len;
  const PetscInt   nm  = lag->zmat ? pic->mat.n : 0;
  Vec              Z, Zall;
  VecScatter       sc;
  const PetscReal *A, *l;
  PetscReal       *zv, *sg;
  PetscInt         kmin = 0, kmax = 0, nempty = 0;

  PetscFunctionBegin;
  PetscCall(DMGetGlobalVector(lag->daz, &Z));
  PetscCall(VecGetArrayRead(lag->L, &l));
  PetscCall(VecGetArray(Z, &zv));
  for (PetscInt i = xs; i < xs + xm; i++) {
    PetscReal *z = zv + (i - xs) * ZF_N;
    z[ZF_XL]     = LL(i - 1, LF_X);
    z[ZF_XR]     = LL(i, LF_X);
    z[ZF_M]      = LL(i, LF_M);
    z[ZF_E]      = LL(i, LF_E);
    z[ZF_U]      = 0.5 * (LL(i - 1, LF_V) + LL(i, LF_V));
    z[ZF_MAT]    = nm ? (PetscReal)lag->zmat[i - gxs] : 0.0;
  }
  PetscCall(VecRestoreArray(Z, &zv));
  PetscCall(VecRestoreArrayRead(lag->L, &l));
  PetscCall(VecScatterCreateToAll(Z, &sc, &Zall));
  PetscCall(VecScatterBegin(sc, Z, Zall, INSERT_VALUES, SCATTER_FORWARD));
  PetscCall(VecScatterEnd(sc, Z, Zall, INSERT_VALUES, SCATTER_FORWARD));
  PetscCall(DMRestoreGlobalVector(lag->daz, &Z));
  PetscCall(VecGetArrayRead(Zall, &A));
  if (lag->periodic) {
    /* the zones cover one period [X_{-1/2}, X_{N-1/2}]; its images k len that meet the domain */
    kmin = (PetscInt)PetscFloorReal((pic->xmin - A[(N - 1) * ZF_N + ZF_XR]) / len) - 1;
    kmax = (PetscInt)PetscCeilReal((pic->xmax - A[ZF_XL]) / len) + 1;
  }
  PetscCall(VecGetArray(pic->state, &sg));
  for (PetscInt c = xs; c < xs + xm; c++) {
    const PetscReal a = PICFace(pic, c), b = PICFace(pic, c + 1);
    PetscReal       M = 0, mom = 0, ie = 0, *s = sg + (c - xs) * PIC_NF;
    PetscReal       Mm[PIC_MAX_MATERIALS], Vm[PIC_MAX_MATERIALS], Em[PIC_MAX_MATERIALS];
    for (PetscInt m = 0; m < nm; m++) Mm[m] = Vm[m] = Em[m] = 0;
    for (PetscInt k = kmin; k <= kmax; k++) {
      const PetscReal sh = k * len;
      for (PetscInt z = FirstZone(A, N, sh, a); z < N && A[z * ZF_N + ZF_XL] + sh < b; z++) {
        const PetscReal *q  = A + z * ZF_N;
        const PetscReal  lo = PetscMax(a, q[ZF_XL] + sh), hi = PetscMin(b, q[ZF_XR] + sh);
        if (hi > lo) {
          const PetscReal dm = q[ZF_M] * (hi - lo) / (q[ZF_XR] - q[ZF_XL]);
          M += dm;
          mom += dm * q[ZF_U];
          ie += dm * q[ZF_E];
          if (nm) {
            const PetscInt m = (PetscInt)q[ZF_MAT];
            Mm[m] += dm;
            Vm[m] += hi - lo;
            Em[m] += dm * q[ZF_E];
          }
        }
      }
    }
    for (PetscInt side = 0; side < 2 && !lag->periodic; side++) {
      if (pic->bc[side] != PIC_BC_INFLOW) continue;
      {
        const PetscReal *w  = pic->inflow[side];
        const PetscReal  lo = side ? PetscMax(a, A[(N - 1) * ZF_N + ZF_XR]) : a, hi = side ? b : PetscMin(b, A[ZF_XL]);
        if (hi > lo) {
          const PetscReal dm = w[0] * (hi - lo);
          M += dm;
          mom += dm * w[1];
          ie += dm * pic->inflowe[side];
          if (nm) {
            const PetscInt m = pic->mat.inflow[side];
            Mm[m] += dm;
            Vm[m] += hi - lo;
            Em[m] += dm * pic->inflowe[side];
          }
        }
      }
    }
    for (PetscInt f = 0; f < PIC_NF; f++) s[f] = 0;
    if (M > 0) {
      s[PIC_F_M]   = M;
      s[PIC_F_RHO] = M / pic->hw[c];
      s[PIC_F_U]   = mom / M;
      s[PIC_F_E]   = ie / M;
    } else nempty++;
    if (nm) PICLagrangeMaterialCell(pic, Mm, Vm, Em, s[PIC_F_RHO], &s[PIC_F_P], &s[PIC_F_C], pic->mat.frac + 2 * (c - xs) * nm);
  }
  if (!nm) {
    PetscCall(PICEOSPressureStrided(pic, xm, PIC_NF, sg + PIC_F_RHO, sg + PIC_F_E, sg + PIC_F_P));
    PetscCall(PICEOSSoundSpeedStrided(pic, xm, PIC_NF, sg + PIC_F_RHO, sg + PIC_F_P, sg + PIC_F_C));
  }
  PetscCall(VecRestoreArray(pic->state, &sg));
  PetscCall(VecRestoreArrayRead(Zall, &A));
  PetscCall(VecScatterDestroy(&sc));
  PetscCall(VecDestroy(&Zall));
  pic->diag.nempty = nempty;
  PetscFunctionReturn(0);
}

/* Total mass sum m_i and energy sum m_i (e_i + (v_{i-1/2}^2 + v_{i+1/2}^2)/4) (each zone's half
   masses on its two nodes: the nodal kinetic energy sum M v^2/2), compensated sums per rank and
   over the ranks, so that the mass is the same to the last bit at every call. */
PetscErrorCode PICLagrangeTotals(PIC pic, PetscReal *mass, PetscReal *energy)
{
  PICLag          *lag = (PICLag *)pic->scheme.data;
  const PetscInt   xs = pic->xs, xm = pic->xm, gxs = pic->gxs;
  const PetscReal *l;
  PetscReal        loc[4] = {0, 0, 0, 0}, ms = 0, mc = 0, es = 0, ec = 0;
  PetscMPIInt      size;
  MPI_Comm         comm = PetscObjectComm((PetscObject)pic);

  PetscFunctionBegin;
  PetscCall(VecGetArrayRead(lag->L, &l));
  for (PetscInt i = xs; i < xs + xm; i++) {
    const PetscReal m = LL(i, LF_M), vl = LL(i - 1, LF_V), vr = LL(i, LF_V);
    PICNeumaierAdd(&loc[0], &loc[1], m);
    PICNeumaierAdd(&loc[2], &loc[3], m * LL(i, LF_E) + 0.25 * m * (vl * vl + vr * vr));
  }
  PetscCall(VecRestoreArrayRead(lag->L, &l));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCallMPI(MPI_Allgather(loc, 4, MPIU_REAL, lag->all, 4, MPIU_REAL, comm));
  for (PetscMPIInt r = 0; r < size; r++) {
    PICNeumaierAdd(&ms, &mc, lag->all[4 * r]);
    PICNeumaierAdd(&ms, &mc, lag->all[4 * r + 1]);
    PICNeumaierAdd(&es, &ec, lag->all[4 * r + 2]);
    PICNeumaierAdd(&es, &ec, lag->all[4 * r + 3]);
  }
  if (mass) *mass = ms + mc;
  if (energy) *energy = es + ec;
  PetscFunctionReturn(0);
}
