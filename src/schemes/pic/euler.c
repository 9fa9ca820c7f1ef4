/*
   The kernels of one PIC step (docs/method.md, equation numbers of the paper):

     PICStateFromAccumulators  cell state (19)-(22) from the deposited sums, viscosity (13)-(16),
                               CFL bound (11)-(12)
     PICEulerStage             momentum (6) and energy (7) with face velocities (10)
     (pass.c: PICParticleStage, energy transfer (17)-(18), density (25), move, and the
      deposit for the next step, fused into one pass over the particles)

   Cell arrays are indexed by global cell number minus the ghosted start gxs; all loops run
   over raw arrays, with the scheme and interpolation chosen once per call.
*/
#include "../../picimpl.h"

#define ST(i, f) st[((i)-gxs) * PIC_NF + (f)]

/* Mirror a cell into a ghost cell beyond a rigid wall: every field copied, velocities negated,
   left and right faces swapped. */
static inline void Mirror(PetscReal *g, const PetscReal *s)
{
  for (PetscInt f = 0; f < PIC_NF; f++) g[f] = s[f];
  g[PIC_F_U]  = -s[PIC_F_U];
  g[PIC_F_U1] = -s[PIC_F_U1];
  g[PIC_F_FL] = -s[PIC_F_FR];
  g[PIC_F_FR] = -s[PIC_F_FL];
}

/* The ghost cell beyond an open end: a copy of the boundary cell (outflow, zero gradient) or
   the prescribed state (inflow) */
static inline void Copy(PetscReal *g, const PetscReal *s)
{
  for (PetscInt f = 0; f < PIC_NF; f++) g[f] = s[f];
}

static inline void Inflow(PIC pic, PetscReal *g, PetscInt side)
{
  const PetscReal *w = pic->inflow[side];

  for (PetscInt f = 0; f < PIC_NF; f++) g[f] = 0;
  g[PIC_F_M]   = w[0] * pic->hw[side ? pic->cells : -1];
  g[PIC_F_RHO] = w[0];
  g[PIC_F_U] = g[PIC_F_U1] = g[PIC_F_FL] = g[PIC_F_FR] = w[1];
  g[PIC_F_P]                                           = w[2];
  g[PIC_F_E]                                           = pic->inflowe[side]; /* by the EOS, at set-up */
  g[PIC_F_C]                                           = pic->inflowc[side];
}

/* Ghost cells beyond the ends of the domain (periodic ends are filled by the DMDA). */
static void FillBoundaries(PIC pic, PetscReal *st)
{
  const PetscInt gxs = pic->gxs, N = pic->cells;
  for (PetscInt side = 0; side < 2; side++) {
    PetscReal *g, *s;
    if (side == 0 && pic->xs != 0) continue;
    if (side == 1 && pic->xs + pic->xm != N) continue;
    g = side ? &ST(N, 0) : &ST(-1, 0);
    s = side ? &ST(N - 1, 0) : &ST(0, 0);
    switch (pic->bc[side]) {
    case PIC_BC_WALL:
      Mirror(g, s);
      break;
    case PIC_BC_OUTFLOW:
      Copy(g, s);
      break;
    case PIC_BC_INFLOW:
      Inflow(pic, g, side);
      break;
    case PIC_BC_PERIODIC:
      break;
    }
  }
}

/* The velocity jump D_i across cell i of the viscosity (13), from the ghosted state st at the
   start of the step */
static inline PetscReal VelocityJump(const PetscReal *st, PetscInt gxs, PetscInt i)
{
  const PetscReal M = ST(i, PIC_F_M);
  return PICFaceVelocity(M, ST(i + 1, PIC_F_M), ST(i, PIC_F_U), ST(i + 1, PIC_F_U)) - PICFaceVelocity(ST(i - 1, PIC_F_M), M, ST(i - 1, PIC_F_U), ST(i, PIC_F_U));
}

/* The fields M ... U1 of n local cells of the state, from s (interleaved, PIC_NF per cell) at
   local cell l0, into the field arrays of the cell loops (pic->kern.fields) */
static void FieldsFromState(PIC pic, const PetscReal *s, PetscInt l0, PetscInt n)
{
  PetscReal     *F  = pic->kern.fields + l0;
  const PetscInt ld = pic->gxm;

  for (PetscInt q = 0; q < PIC_NKF; q++)
    for (PetscInt l = 0; l < n; l++) F[q * ld + l] = s[l * PIC_NF + q];
}

/* The field arrays at the first owned cell (field q of owned cell i at f[q gxm + i - xs]) */
static inline PetscReal *OwnedFields(PIC pic)
{
  return pic->kern.fields + (pic->xs - pic->gxs);
}

/* The move faces of the step, contiguous, from the left face of the first owned cell (index -1),
   in the cell loops' scratch (after the density factors of a registered update, before the
   energy stage's own scratch, gridkern.c) */
static inline PetscReal *MoveFaces(PIC pic)
{
  return pic->kern.cellscratch + 2 * pic->xm + 1;
}

/* Ghost update of the whole cell state, then the wall mirrors; the ghost cells' field arrays
   with them (the owned cells' are written by the loops that write the state). */
static PetscErrorCode StateToLocal(PIC pic, PetscReal **st)
{
  PetscFunctionBegin;
  /* the owned cells of lstate are the global state's (gridcreate.c, PICVecAliasOwned()) */
  PetscCall(VecGetArray(pic->lstate, st));
  PetscCall(PICGhostExchange(pic, *st, PIC_NF, PIC_GHOST_INSERT));
  FillBoundaries(pic, *st);
  FieldsFromState(pic, *st, 0, 1);
  FieldsFromState(pic, *st + (pic->gxm - 1) * PIC_NF, pic->gxm - 1, 1);
  PetscFunctionReturn(0);
}

/* The ghost cells of the local cell state brought up to date from the global one, and the field
   arrays of every cell (after a repartition of the grid: the state and the deposit sums copied
   to the new layout). Collective. */
PetscErrorCode PICStateGhostUpdate(PIC pic)
{
  PetscReal *st;

  PetscFunctionBegin;
  PetscCall(StateToLocal(pic, &st));
  FieldsFromState(pic, st, 0, pic->gxm);
  PetscCall(VecRestoreArray(pic->lstate, &st));
  {
    /* and the deposit's sums that the energy stage reads (StateBody() wrote them) */
    const PetscReal *acc;
    PetscReal       *F = pic->kern.fields + (pic->xs - pic->gxs);
    PetscCall(VecGetArrayRead(pic->acc, &acc));
    for (PetscInt i = 0; i < pic->xm; i++) {
      F[PIC_K_ME * pic->gxm + i] = acc[i * PIC_NA + PIC_A_ME];
      F[PIC_K_MP * pic->gxm + i] = acc[i * PIC_NA + PIC_A_MP];
    }
    PetscCall(VecRestoreArrayRead(pic->acc, &acc));
  }
  PetscFunctionReturn(0);
}

/* The artificial viscosity w of the owned cells into the local state st and the local CFL bound
   (11) with the viscous signal speed: a registered viscosity by one call on arrays, the
   standard (13)-(15) inline */
static PetscErrorCode ViscosityAndTimeStep(PIC pic, PetscReal *st, PetscReal *dtout)
{
  const PetscInt   xm = pic->xm, gxs = pic->gxs, xs = pic->xs;
  const PetscReal *hw = pic->hw;
  const PetscReal  nu = pic->nu, mu = pic->mu;
  PetscReal        dt = PETSC_MAX_REAL;

  PetscFunctionBegin;
  if (!pic->visc.standard) {
    /* a registered viscosity: D, rho and c of the owned cells into arrays, one call */
    PetscReal *D = pic->kern.cellscratch, *w = D + xm, *sp = w + xm;
    for (PetscInt i = xs; i < xs + xm; i++) D[i - xs] = VelocityJump(st, gxs, i);
    PetscReal *fw = OwnedFields(pic) + PIC_F_W * pic->gxm;
    PetscCall(PICViscosityStrided(pic, xm, PIC_NF, &ST(xs, PIC_F_RHO), &ST(xs, PIC_F_C), 1, D, w, sp));
    for (PetscInt i = xs; i < xs + xm; i++) {
      const PetscReal Di = D[i - xs], c = ST(i, PIC_F_C);
      ST(i, PIC_F_W) = fw[i - xs] = w[i - xs];
      if (ST(i, PIC_F_M) > 0) {
        const PetscReal visc = Di < -PIC_COMPRESSION_EPS * (PetscAbsReal(ST(i, PIC_F_U)) + c) ? sp[i - xs] : 0.0;
        const PetscReal spd  = PetscAbsReal(ST(i, PIC_F_U)) + c + visc;
        if (spd > 0) dt = PetscMin(dt, pic->cfl * hw[i] / spd);
      }
    }
  } else dt = (*PICGridKernels(pic)->visctime)(xm, &ST(xs, 0), OwnedFields(pic), pic->gxm, hw + xs, nu, mu, pic->cfl, pic->kern.cellscratch); /* (13)-(15), gridkern.c */
  *dtout = dt;
  PetscFunctionReturn(0);
}

/*
   Cell state from the deposit sums of the owned cells, ghost exchange, artificial viscosity
   and the local CFL bound on the owned cells, and a second exchange for the ghosts' viscosity.

   Empty cells (no particles) are vacuum: M = rho = p = e = w = 0 and u = 0; a face between a
   gas cell and an empty one is a free surface (see PICFaceVelocity() and PICEulerStage()).
*/
PetscErrorCode PICStateFromAccumulators(PIC pic)
{
  const PetscReal *acc;
  PetscReal       *sg, *st;
  const PetscInt   xm = pic->xm, xs = pic->xs;
  const PetscReal  gm1 = pic->gamma - 1.0, gpinf = pic->gamma * pic->eos.pinf;
  const PetscReal *hiw   = pic->hiw; /* local inverse widths (1/h on a uniform grid) */
  const PetscBool  indiv = PICGetParticleMethod(pic)->individual, stiff = pic->eos.stiffened, pvol = (PetscBool)(pic->pavg == PIC_PRESSURE_VOLUME);
  PetscReal        dt     = PETSC_MAX_REAL;
  PetscInt         nempty = 0;

  PetscFunctionBegin;
  PetscCall(PetscLogStagePush(PIC_StageDeposit));
  PetscCall(PetscLogEventBegin(PIC_Deposit, 0, 0, 0, 0));
  PetscCall(VecGetArrayRead(pic->acc, &acc));
  PetscCall(VecGetArray(pic->state, &sg));
  {
    PetscReal     *f  = OwnedFields(pic);
    const PetscInt ld = pic->gxm;
    nempty            = (*PICGridKernels(pic)->state)(xm, acc, f, ld, hiw + xs, gm1, gpinf, (indiv ? 1 : 0) + (stiff ? 2 : 0) + (pvol ? 4 : 0), pic->kern.cellscratch);
    PetscCall(VecRestoreArrayRead(pic->acc, &acc));
    /* the equation of state over the owned cells, once: classic p(rho_i, e_i); the sound speed
       c(rho_i, p_i) for both: a stiffened gas's in the loop that writes the state, a registered
       EOS's on the field arrays before it */
    if (pic->mat.n >= 2) {
      (*PICGridKernels(pic)->pack)(xm, f, ld, sg, pic->gamma, pic->eos.pinf, 3);
      PetscCall(PICMaterialsCellState(pic, sg)); /* mixed cells: materials.c */
      FieldsFromState(pic, sg, xs - pic->gxs, xm);
    } else if (stiff) (*PICGridKernels(pic)->pack)(xm, f, ld, sg, pic->gamma, pic->eos.pinf, indiv ? 1 : 2);
    else {
      if (!indiv) PetscCall(PICEOSPressureStrided(pic, xm, 1, f + PIC_F_RHO * ld, f + PIC_F_E * ld, f + PIC_F_P * ld));
      PetscCall(PICEOSSoundSpeedStrided(pic, xm, 1, f + PIC_F_RHO * ld, f + PIC_F_P * ld, f + PIC_F_C * ld));
      (*PICGridKernels(pic)->pack)(xm, f, ld, sg, pic->gamma, pic->eos.pinf, 0);
    }
  }
  PetscCall(VecRestoreArray(pic->state, &sg));

  PetscCall(StateToLocal(pic, &st));
  PetscCall(ViscosityAndTimeStep(pic, st, &dt)); /* w into the owned cells of lstate: those are the global state's */
  PetscCall(VecRestoreArray(pic->lstate, &st));
  /* the momentum equation needs P = p + w of the neighbours */
  PetscCall(StateToLocal(pic, &st));
  PetscCall(VecRestoreArray(pic->lstate, &st));
  pic->dtcfl       = dt;
  pic->diag.nempty = nempty;
  PetscCall(PetscLogEventEnd(PIC_Deposit, 0, 0, 0, 0));
  PetscCall(PetscLogStagePop());
  PetscFunctionReturn(0);
}

/* The work done on the gas through each end in this step and the velocity of the end faces
   (pic->ends.bwork, pic->ends.bvel), from the ghosted state st and the move faces */
static void EndFaces(PIC pic, PetscReal tau, const PetscReal *st)
{
  const PetscInt xs = pic->xs, xm = pic->xm, gxs = pic->gxs;
  const PICCoef *cf = pic->kern.coef;

  /* energy that enters through the ends in this step: tau times the flux
     (P_g ubar_0 + P_0 ubar_g)/2 of the flux form of (6)-(7) (zero at walls and free surfaces),
     and the velocity of the end faces, with which gas enters at an inflow end */
  for (PetscInt side = 0; side < 2; side++) {
    const PetscInt b = side ? pic->cells - 1 : 0, g = side ? pic->cells : -1;
    pic->ends.bwork[side] = 0;
    pic->ends.bvel[side]  = 0;
    if (pic->bc[side] == PIC_BC_PERIODIC || !(b >= xs && b < xs + xm)) continue;
    {
      const PetscReal Mb = ST(b, PIC_F_M), Mg = ST(g, PIC_F_M);
      const PetscReal ub = 0.5 * (ST(b, PIC_F_U) + ST(b, PIC_F_U1)), ug = 0.5 * (ST(g, PIC_F_U) + ST(g, PIC_F_U1));
      const PetscReal Pb = ST(b, PIC_F_P) + ST(b, PIC_F_W), Pg = ST(g, PIC_F_P) + ST(g, PIC_F_W);
      const PetscReal flux  = (Mb > 0 && Mg > 0) ? 0.5 * (Pb * ug + Pg * ub) : 0.0; /* in the +x direction */
      pic->ends.bwork[side] = side ? -tau * flux : tau * flux;
      pic->ends.bvel[side]  = side ? cf[b - gxs].face : cf[b - 1 - gxs].face;
    }
  }
}

/* (7), the transfer coefficients (17)-(18) and the density factor (25) of the owned cells into
   pic->kern.coef, the cells that need the floor pass into pic->kern.cflag; the first cell that fails
   the step (*bad, -1: none) and what failed there (*what) */
static PetscErrorCode EnergyAndCoefficients(PIC pic, PetscReal tau, const PetscReal *st, PetscInt *badout, PetscInt *whatout)
{
  PetscInt             bad = -1, what = 0;
  const PetscReal     *emin;
  const PetscInt       xs = pic->xs, xm = pic->xm, gxs = pic->gxs;
  const PetscReal     *hiw = pic->hiw, *U = pic->kern.ufc;
  PICCoef             *cf    = pic->kern.coef;
  const PICDensityKind dk    = pic->dupd.kind; /* the density update, chosen once per call */
  const PetscReal     *dfac  = NULL;           /* a registered one's factors of the owned cells */
  const PetscBool      exvol = (PetscBool)(PICGetParticleMethod(pic)->individual && PICExchangeByVolume(pic)), relax = (PetscBool)(exvol && pic->exch == PIC_EXCHANGE_RELAX);

  PetscFunctionBegin;
  /* the density factors of a registered density update: one call on the owned cells' tD
     (src/density/); the built-ins are evaluated inline below */
  if (dk == PIC_DUPD_ARRAY && PICGetParticleMethod(pic)->individual) {
    PetscReal *tD = pic->kern.cellscratch, *fac = tD + xm;
    for (PetscInt i = xs; i < xs + xm; i++) tD[i - xs] = tau * (cf[i - gxs].face - cf[i - 1 - gxs].face) * hiw[i];
    PetscCall(PICDensityUpdateFactors(pic, xm, tD, fac));
    dfac = fac;
  }
  /* (7), the transfer coefficients (17)-(18) and the density factor (25): one vectorised loop
     (gridkern.c); the paper's exp(-tau D) here, a scalar loop (a vector exp would not give the
     scalar one's bits) */
  PetscCall(VecGetArrayRead(pic->emin, &emin));
  {
    const int      mode  = (exvol ? 1 : 0) + (relax ? 2 : 0) + (pic->visc.standard ? 4 : 0);
    const int      fac   = (dk == PIC_DUPD_VOLUME || dk == PIC_DUPD_JACOBIAN) ? 1 : (dfac ? 2 : 0);
    const PetscInt first = (*PICGridKernels(pic)->energy)(xm, OwnedFields(pic), pic->gxm, emin, U + (xs - gxs), cf + (xs - gxs), MoveFaces(pic), pic->kern.cflag + (xs - gxs), pic->kern.cs + (xs - gxs), hiw + xs, dfac, tau, pic->mu, mode, fac, MoveFaces(pic) + xm + 1);
    if (first < xm) bad = xs + first;
  }
  if (dk == PIC_DUPD_EXP)
    for (PetscInt i = xs; i < xs + xm; i++) {
      const PetscInt l = i - gxs;
      if (!(ST(i, PIC_F_M) > 0)) continue;
      cf[l].rho = PetscExpReal(-tau * (cf[l].face - cf[l - 1].face) * hiw[i]);
      if (PetscUnlikely(!(cf[l].rho > 0) || !PICIsFinite(cf[l].rho)) && (bad < 0 || i < bad)) bad = i;
    }
  if (bad >= 0) {
    /* what failed in the first failed cell, as the kernel tested it */
    const PetscInt  l  = bad - gxs;
    const PetscReal e1 = ST(bad, PIC_F_E) - tau * (ST(bad, PIC_F_P) + ST(bad, PIC_F_W)) * (U[l] - U[l - 1]) / ST(bad, PIC_F_M);
    what               = !PICIsFinite(ST(bad, PIC_F_U1)) ? PIC_BAD_VELOCITY_NAN : (!PICIsFinite(e1) ? PIC_BAD_ENERGY_NAN : (!(e1 >= 0) ? PIC_BAD_ENERGY_NEGATIVE : PIC_BAD_DENSITY));
  }
  PetscCall(VecRestoreArrayRead(pic->emin, &emin));
  *badout  = bad;
  *whatout = what;
  PetscFunctionReturn(0);
}

/* The quadratic kernel reaches the faces xs-3/2 and xs+xm+1/2, the outer faces of the ghost
   cells: exchange the cells' move face velocities */
static PetscErrorCode ExchangeMoveFaces(PIC pic)
{
  PetscReal     *sg, *st;
  const PetscInt xs = pic->xs, xm = pic->xm, gxs = pic->gxs;
  PICCoef       *cf = pic->kern.coef;

  PetscFunctionBegin;
  /* the faces xs-3/2 and xs+xm+1/2 are the outer faces of the ghost cells: exchange the
     cells' face velocities */
  PetscCall(VecGetArray(pic->state, &sg));
  for (PetscInt i = xs; i < xs + xm; i++) {
    sg[(i - xs) * PIC_NF + PIC_F_FL] = cf[i - 1 - gxs].face;
    sg[(i - xs) * PIC_NF + PIC_F_FR] = cf[i - gxs].face;
  }
  PetscCall(VecRestoreArray(pic->state, &sg));
  PetscCall(StateToLocal(pic, &st));
  cf[-1].face     = ST(xs - 1, PIC_F_FL);
  cf[xm + 1].face = ST(xs + xm, PIC_F_FR);
  PetscCall(VecRestoreArray(pic->lstate, &st));
  PetscFunctionReturn(0);
}

/*
   The jacobian density update with the quadratic kernel: the particle's factor 1/(1 + tau v'(x))
   with v' linear along the cell, so that it is positive for every particle of the cell if
   1 + tau v' is at both faces. The first owned gas cell where it is not (-1: none); needs the
   exchanged move faces.
*/
static PetscInt QuadraticJacobianCheck(PIC pic, PetscReal tau, const PetscReal *st)
{
  const PetscInt   xs = pic->xs, xm = pic->xm, gxs = pic->gxs;
  const PICCoef   *cf = pic->kern.coef;
  const PetscReal *qw = pic->qw, *hiw = pic->hiw;

  for (PetscInt i = xs; i < xs + xm; i++) {
    const PetscInt  l  = i - gxs;
    const PetscReal df = cf[l].face - cf[l - 1].face;
    PetscReal       q, dl, dr;
    if (!(ST(i, PIC_F_M) > 0)) continue;
    /* the centre term of SourceCell() (pass.c) and the derivative of PIC_VELOCITY there */
    if (pic->uniform) {
      q  = 0.25 * (cf[l - 1].face + cf[l].face - cf[l - 2].face - cf[l + 1].face);
      dl = 1.0 + tau * pic->hinv * (df + q);
      dr = 1.0 + tau * pic->hinv * (df - q);
    } else {
      q  = qw[4 * i] * cf[l - 2].face + qw[4 * i + 1] * cf[l - 1].face + qw[4 * i + 2] * cf[l].face + qw[4 * i + 3] * cf[l + 1].face;
      dl = 1.0 + tau * hiw[i] * (df + q);
      dr = 1.0 + tau * hiw[i] * (df - q);
    }
    if (!(dl > 0 && dr > 0) || !PICIsFinite(dl) || !PICIsFinite(dr)) return i;
  }
  return -1;
}

/*
   Eulerian stage with time step tau: (6) for u^{n+1}, a ghost exchange of u^{n+1}, the face
   velocities (10) and (7) for e^{n+1}.

   Free surfaces (faces next to an empty cell) have zero pressure in (6) and move with the
   time-averaged velocity of the gas cell beside them in (7). This is the one choice that keeps
   the total energy exact: with it the energy flux (P_{i+1} ubar_i + P_i ubar_{i+1})/2 through
   every face between gas cells is unchanged and no energy flows into the vacuum. (Treating the
   empty cell as a cell at rest with P = 0 would also conserve energy, but pushes the gas back
   with P_i/2 and heats the edge cell as if compressed.) Nothing on the particles changes here, so a step that
   would give a negative cell energy is reported (*ok = false, collectively) and can be retried
   with a smaller tau at the cost of this grid pass only.

   On success it leaves the per-cell coefficients of the particle update, with the move
   velocities, in pic->kern.coef, and the cells that need the floor pass in pic->kern.cflag.*/
PetscErrorCode PICEulerStage(PIC pic, PetscReal tau, PetscBool *ok, PetscInt *badcell)
{
  PetscReal     *sg, *st;
  const PetscInt xs = pic->xs, xm = pic->xm, gxs = pic->gxs;
  PetscInt       bad = -1, what = 0, lbad[2], gbad[2];
  PICCoef       *cf  = pic->kern.coef;
  PetscBool      avg = (PetscBool)(pic->move == PIC_MOVE_AVERAGE);

  PetscFunctionBegin;
  PetscCall(PetscLogStagePush(PIC_StageEuler));
  PetscCall(PetscLogEventBegin(PIC_Euler, 0, 0, 0, 0));
  PetscCall(VecGetArray(pic->state, &sg));
  /* (6): rho_i h_i = M_i, face pressures (9) */
  (*PICGridKernels(pic)->momentum)(xm, OwnedFields(pic), pic->gxm, sg, tau);
  PetscCall(VecRestoreArray(pic->state, &sg));
  PetscCall(StateToLocal(pic, &st));

  /* (10) on the faces j+1/2 of the owned cells, j = xs-1 .. xs+xm-1 (index j - gxs): the work
     faces in U[], the move faces in cf[].face */
  {
    (*PICGridKernels(pic)->faces)(xm, OwnedFields(pic), pic->gxm, pic->kern.ufc + (xs - gxs), cf + (xs - gxs), MoveFaces(pic), avg);
    EndFaces(pic, tau, st);
    PetscCall(EnergyAndCoefficients(pic, tau, st, &bad, &what));
  }
  PetscCall(VecRestoreArray(pic->lstate, &st));
  if (pic->interp.kind != PIC_KERNEL_LINEAR) PetscCall(ExchangeMoveFaces(pic));
  if (PICGetParticleMethod(pic)->individual && pic->dupd.kind == PIC_DUPD_JACOBIAN && pic->interp.kind == PIC_KERNEL_QUADRATIC) {
    /* the particles' own density factors must be positive (the cell's was checked above) */
    PetscInt jbad;
    PetscCall(VecGetArray(pic->lstate, &st));
    jbad = QuadraticJacobianCheck(pic, tau, st);
    PetscCall(VecRestoreArray(pic->lstate, &st));
    if (jbad >= 0 && (bad < 0 || jbad < bad)) {
      bad  = jbad;
      what = PIC_BAD_DENSITY;
    }
  }
  if (pic->interp.kind == PIC_KERNEL_ARRAY) {
    /* a registered kernel's velocities (and derivatives) now, so that a bad factor fails the step */
    PetscInt vbad;
    PetscCall(PICParticlesExternalVelocities(pic, tau, &vbad));
    if (vbad >= 0 && (bad < 0 || vbad < bad)) {
      bad  = vbad;
      what = PIC_BAD_DENSITY;
    }
  }

  /* the cell and what failed there in one integer, so that one reduction agrees on both */
  lbad[0] = bad >= 0 ? 1 : 0;
  lbad[1] = bad >= 0 ? bad * PIC_BAD_N + what : -1;
  PetscCall(MPIU_Allreduce(lbad, gbad, 2, MPIU_INT, MPI_MAX, PetscObjectComm((PetscObject)pic)));
  *ok = (PetscBool)(gbad[0] == 0);
  if (badcell) *badcell = gbad[1] >= 0 ? gbad[1] / PIC_BAD_N : -1;
  pic->badwhat = gbad[1] >= 0 ? gbad[1] % PIC_BAD_N : 0;
  PetscCall(PetscLogEventEnd(PIC_Euler, 0, 0, 0, 0));
  PetscCall(PetscLogStagePop());
  PetscFunctionReturn(0);
}
