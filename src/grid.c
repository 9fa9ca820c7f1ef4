/*
   The faces of the grid: uniform, stretched (geometric progression or a table of faces) and
   adaptive (-pic_grid).

   The scheme (6)-(7) of the paper is written with cell widths h_i: the cell density is
   M_i/h_i, the CFL bound and the viscous signal speed use h_i, the particle density factor
   (25) divides the face velocity jump by h_i, and the interpolation of the face velocities to
   a particle uses its position in its own cell. Everything else (face velocities, pressures,
   energies) is per cell already.

   The face table is the same on every rank (N + 1 numbers, built by the same arithmetic from
   the same data on every rank), so that a particle is in the same cell whatever the
   partition, and a repartition (balance.c) does not touch it.

   Adaptive grid: every -pic_grid_interval steps the faces are placed anew so that each cell
   holds the same integral of a monitor function
       w = 1 + alpha L max(|d rho/dx| / rho, |d p/dx| / p)
   (relative gradients of density and pressure of the cell state, L the domain length; jumps
   between neighbour cells below -pic_grid_noise over their particle counts are counting noise
   and left out), smoothed by -pic_grid_smooth passes of (1 2 1)/4; the widths are then kept
   between -pic_grid_min_width and -pic_grid_max_width times the uniform width and within
   -pic_grid_ratio of their neighbours, and each face moves -pic_grid_relax of the way.
   The particles carry the whole state and are not touched: a regrid is a re-binning of the
   particles into the new cells and a new deposit, so mass, momentum and total energy (sums
   over the particles) are unchanged to the last bit.
*/
#include "picimpl.h"

/* Fills the ghost faces beyond the ends, the widths and the quadratic weights from the faces
   xf[0..N] already in place. */
static PetscErrorCode GridDerived(PIC pic)
{
  const PetscInt  N  = pic->cells;
  PetscReal      *xf = pic->xf, *hw = pic->hw, *hiw = pic->hiw;
  const PetscBool per = (PetscBool)(pic->bc[0] == PIC_BC_PERIODIC);

  PetscFunctionBegin;
  if (pic->uniform) {
    for (PetscInt c = -2; c < N + 2; c++) {
      hw[c]  = pic->h;
      hiw[c] = pic->hinv;
    }
    xf[-1]    = pic->xmin - pic->h;
    xf[-2]    = pic->xmin - 2 * pic->h;
    xf[N + 1] = pic->xmax + pic->h;
    xf[N + 2] = pic->xmax + 2 * pic->h;
  } else {
    for (PetscInt c = 0; c < N; c++) {
      hw[c] = xf[c + 1] - xf[c];
      PetscCheck(hw[c] > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "the grid's face %" PetscInt_FMT " at x = %g is not to the right of face %" PetscInt_FMT " at x = %g: faces must increase", c + 1, (double)xf[c + 1], c, (double)xf[c]);
      hiw[c] = 1.0 / hw[c];
    }
    /* ghost cells: the cells at the other end (periodic), or the mirror images of the end
       cells (the ghost state of a wall is a mirror image, of an open end a copy) */
    hw[-1]    = per ? hw[N - 1] : hw[0];
    hw[-2]    = per ? hw[N - 2] : hw[1];
    hw[N]     = per ? hw[0] : hw[N - 1];
    hw[N + 1] = per ? hw[1] : hw[N - 2];
    for (PetscInt c = -2; c < 0; c++) hiw[c] = 1.0 / hw[c];
    for (PetscInt c = N; c < N + 2; c++) hiw[c] = 1.0 / hw[c];
    xf[-1]    = xf[0] - hw[-1];
    xf[-2]    = xf[-1] - hw[-2];
    xf[N + 1] = xf[N] + hw[N];
    xf[N + 2] = xf[N + 1] + hw[N + 1];
  }
  /* The quadratic interpolation in cell c (src/schemes/pic/pass.c): the parabola through the faces
     c-1/2, c+1/2 whose value at the centre m is the mean of the parabolas through the faces
     c-3/2, c-1/2, c+1/2 and c-1/2, c+1/2, c+3/2 there: v = fl + (fr - fl) xi + xi (1 - xi) q
     with q = 4 (v(m) - (fl + fr)/2) = sum_j qw[4c + j] f_j over the four faces. On a uniform
     grid qw = (-1, 1, 1, -1)/4, the formula of the uniform kernel. */
  for (PetscInt c = 0; c < N; c++) {
    const PetscReal a = xf[c - 1], b = xf[c], cc = xf[c + 1], d = xf[c + 2], m = 0.5 * (b + cc);
    const PetscReal L0 = (m - b) * (m - cc) / ((a - b) * (a - cc)), L1 = (m - a) * (m - cc) / ((b - a) * (b - cc)), L2 = (m - a) * (m - b) / ((cc - a) * (cc - b));
    const PetscReal R1 = (m - cc) * (m - d) / ((b - cc) * (b - d)), R2 = (m - b) * (m - d) / ((cc - b) * (cc - d)), R3 = (m - b) * (m - cc) / ((d - b) * (d - cc));
    pic->qw[4 * c + 0] = 2 * L0;
    pic->qw[4 * c + 1] = 2 * (L1 + R1) - 2;
    pic->qw[4 * c + 2] = 2 * (L2 + R2) - 2;
    pic->qw[4 * c + 3] = 2 * R3;
  }
  PetscFunctionReturn(0);
}

/* Allocates the face arrays for pic->cells cells (once per run: the cell count is fixed) */
static PetscErrorCode GridAlloc(PIC pic)
{
  const PetscInt N = pic->cells;

  PetscFunctionBegin;
  if (pic->xfmem) PetscFunctionReturn(0);
  PetscCall(PetscMalloc4(N + 5, &pic->xfmem, 2 * (N + 4), &pic->hwmem, 4 * N, &pic->qw, 6 * (N + 1), &pic->grid.work));
  pic->xf  = pic->xfmem + 2;
  pic->hw  = pic->hwmem + 2;
  pic->hiw = pic->hwmem + (N + 4) + 2;
  PetscFunctionReturn(0);
}

PetscErrorCode PICGridFreeFaces(PIC pic)
{
  PetscFunctionBegin;
  PetscCall(PetscFree4(pic->xfmem, pic->hwmem, pic->qw, pic->grid.work));
  pic->xf = pic->hw = pic->hiw = NULL;
  PetscFunctionReturn(0);
}

/* The cell centres as the DMDA's coordinates (the output's /grid/x) */
PetscErrorCode PICGridSetCoordinates(PIC pic)
{
  PetscFunctionBegin;
  if (pic->uniform) {
    /* a periodic DMDA spaces its points by (max - min)/M, a non-periodic one by (max - min)/(M - 1) */
    if (pic->bc[0] == PIC_BC_PERIODIC) PetscCall(DMDASetUniformCoordinates(pic->da, pic->xmin + 0.5 * pic->h, pic->xmax + 0.5 * pic->h, 0, 0, 0, 0));
    else PetscCall(DMDASetUniformCoordinates(pic->da, pic->xmin + 0.5 * pic->h, pic->xmax - 0.5 * pic->h, 0, 0, 0, 0));
  } else {
    DM         cdm;
    Vec        X;
    PetscReal *x;
    PetscCall(DMGetCoordinateDM(pic->da, &cdm));
    PetscCall(DMCreateGlobalVector(cdm, &X));
    PetscCall(VecGetArray(X, &x));
    for (PetscInt i = 0; i < pic->xm; i++) x[i] = 0.5 * (pic->xf[pic->xs + i] + pic->xf[pic->xs + i + 1]);
    PetscCall(VecRestoreArray(X, &x));
    PetscCall(DMSetCoordinates(pic->da, X));
    PetscCall(VecDestroy(&X));
  }
  PetscFunctionReturn(0);
}

/* The faces as a parallel Vec of cells + 1 entries (each rank the left faces of its cells, the
   last rank also xmax), for the output and the checkpoint. Collective. */
PetscErrorCode PICGridGetFacesVec(PIC pic, Vec *F)
{
  PetscReal *f;
  PetscInt   nl = pic->xm + (pic->xs + pic->xm == pic->cells ? 1 : 0);

  PetscFunctionBegin;
  PetscCall(VecCreateMPI(PetscObjectComm((PetscObject)pic), nl, pic->cells + 1, F));
  PetscCall(PetscObjectSetName((PetscObject)*F, "faces"));
  PetscCall(VecGetArray(*F, &f));
  for (PetscInt i = 0; i < nl; i++) f[i] = pic->xf[pic->xs + i];
  PetscCall(VecRestoreArray(*F, &f));
  PetscFunctionReturn(0);
}

/* The faces from a parallel Vec of cells + 1 entries (a checkpoint's), onto every rank.
   Collective. */
PetscErrorCode PICGridSetFacesFromVec(PIC pic, Vec F)
{
  VecScatter       sc;
  Vec              all;
  const PetscReal *f;

  PetscFunctionBegin;
  PetscCall(VecScatterCreateToAll(F, &sc, &all));
  PetscCall(VecScatterBegin(sc, F, all, INSERT_VALUES, SCATTER_FORWARD));
  PetscCall(VecScatterEnd(sc, F, all, INSERT_VALUES, SCATTER_FORWARD));
  PetscCall(VecGetArrayRead(all, &f));
  if (!pic->uniform) PetscCall(PICGridSetFacesInternal(pic, f)); /* a uniform grid's faces are xmin + c h */
  PetscCall(VecRestoreArrayRead(all, &f));
  PetscCall(VecScatterDestroy(&sc));
  PetscCall(VecDestroy(&all));
  PetscCall(PICGridSetCoordinates(pic));
  PetscFunctionReturn(0);
}

/* Takes the faces f[0..N] (f[0] = xmin, f[N] = xmax) as the grid's. Not collective: every rank
   must give the same faces. */
PetscErrorCode PICGridSetFacesInternal(PIC pic, const PetscReal f[])
{
  PetscFunctionBegin;
  PetscCall(GridAlloc(pic));
  if (f != pic->xf) PetscCall(PetscArraycpy(pic->xf, f, pic->cells + 1));
  pic->xf[0]          = pic->xmin;
  pic->xf[pic->cells] = pic->xmax;
  PetscCall(GridDerived(pic));
  PetscFunctionReturn(0);
}

/*
   New faces Y[0..N] that equidistribute the monitor w[] (piecewise constant on the cells of
   X[]), then the limits: hmin <= widths <= hmax, and neighbour widths within the ratio r. The
   limits are met by clipping the widths to [hmin, hmax], capping every width at r times its neighbours
   (one sweep each way suffices) and scaling all widths to fill the domain, repeated a fixed
   number of times. W is scratch of N + 1.
*/
static void Equidistribute(PetscInt N, const PetscReal X[], const PetscReal w[], PetscReal hmin, PetscReal hmax, PetscReal r, PetscReal W[], PetscReal h[], PetscReal Y[])
{
  const PetscReal L = X[N] - X[0];
  PetscInt        c = 0;

  W[0] = 0;
  for (PetscInt i = 0; i < N; i++) W[i + 1] = W[i] + w[i] * (X[i + 1] - X[i]);
  Y[0] = X[0];
  Y[N] = X[N];
  for (PetscInt k = 1; k < N; k++) {
    const PetscReal t = W[N] * ((PetscReal)k / N);
    while (c < N - 1 && W[c + 1] < t) c++;
    Y[k] = X[c] + (W[c + 1] > W[c] ? (t - W[c]) / (W[c + 1] - W[c]) : 0.0) * (X[c + 1] - X[c]);
  }
  for (PetscInt i = 0; i < N; i++) h[i] = Y[i + 1] - Y[i];
  /* a fixed number of rounds, not "until converged": a test on the round-off of the scaling
     would make the faces jump with the last bits of the cell state (and differ between rank
     counts); the minimum then holds to about (1 - hmin N/L)^rounds */
  for (PetscInt it = 0; it < 32; it++) {
    PetscReal S = 0, s;
    for (PetscInt i = 0; i < N; i++) h[i] = PetscMin(PetscMax(h[i], hmin), hmax);
    for (PetscInt i = 0; i + 1 < N; i++) h[i + 1] = PetscMin(h[i + 1], r * h[i]);
    for (PetscInt i = N - 2; i >= 0; i--) h[i] = PetscMin(h[i], r * h[i + 1]);
    for (PetscInt i = 0; i < N; i++) S += h[i];
    s = L / S;
    for (PetscInt i = 0; i < N; i++) h[i] *= s;
  }
  for (PetscInt i = 0; i + 1 < N; i++) Y[i + 1] = Y[i] + h[i];
  /* the round-off of the sum goes into the last cell */
  Y[N] = X[N];
}

/*
   The monitor function of the adaptive grid on the cells of X[] with cell values rho[] and
   p[] (see the top of this file), into w[]; tmp is scratch of N.
*/
static void Monitor(PIC pic, PetscInt N, const PetscReal X[], const PetscReal rho[], const PetscReal p[], const PetscReal cnt[], PetscReal w[], PetscReal tmp[])
{
  const PetscReal  L    = X[N] - X[0];
  const PetscReal *q[2] = {rho, p};

  for (PetscInt c = 0; c < N; c++) {
    const PetscInt  l = c > 0 ? c - 1 : 0, r = c < N - 1 ? c + 1 : N - 1;
    const PetscReal dx = 0.5 * (X[r] + X[r + 1]) - 0.5 * (X[l] + X[l + 1]);
    /* the counting noise of the two cells' particle counts (the start's ppc without counts) */
    const PetscReal nl = cnt ? cnt[l] : (PetscReal)pic->ppc, nr = cnt ? cnt[r] : (PetscReal)pic->ppc;
    const PetscReal noise = (nl > 0 && nr > 0) ? 0.5 * pic->grid.noise * (1.0 / nl + 1.0 / nr) : PETSC_MAX_REAL;
    PetscReal       g     = 0;
    for (PetscInt j = 0; j < 2; j++) {
      const PetscReal a = q[j][l], b = q[j][r], s = 0.5 * (PetscAbsReal(a) + PetscAbsReal(b));
      /* the relative jump less the counting noise of the particles: a cell's mass is a whole
         number of particle masses, so its density varies by about 1/n from cell to cell in a
         uniform gas of n particles per cell, and by more when a face moves past a particle; a
         monitor that saw this noise would place faces by it (refining a rarefied gas, whose
         cells hold few particles), and a face moved by eps would move the next faces by more
         (rho = M/h): the grid would amplify round-off from regrid to regrid */
      if (s > 0) g = PetscMax(g, PetscMax(PetscAbsReal(b - a) / s - noise, 0.0) / dx);
    }
    w[c] = 1 + pic->grid.alpha * L * g;
  }
  for (PetscInt it = 0; it < pic->grid.smooth; it++) {
    for (PetscInt c = 0; c < N; c++) tmp[c] = w[c];
    for (PetscInt c = 0; c < N; c++) w[c] = 0.25 * (tmp[c > 0 ? c - 1 : 0] + 2 * tmp[c] + tmp[c < N - 1 ? c + 1 : N - 1]);
  }
}

/* New faces into pic->xf from the cell values rho[], p[] and particle counts cnt[] (NULL: the
   start's ppc) of all N cells on the present faces, each face moved the fraction relax of the way */
static PetscErrorCode Regrid(PIC pic, const PetscReal rho[], const PetscReal p[], const PetscReal cnt[], PetscReal relax)
{
  const PetscInt N = pic->cells;
  PetscReal     *w = pic->grid.work, *tmp = w + (N + 1), *W = tmp + (N + 1), *h = W + (N + 1), *Y = h + (N + 1), *X = Y + (N + 1);

  PetscFunctionBegin;
  PetscCall(PetscArraycpy(X, pic->xf, N + 1));
  Monitor(pic, N, X, rho, p, cnt, w, tmp);
  Equidistribute(N, X, w, pic->grid.minwidth * pic->h, pic->grid.maxwidth * pic->h, pic->grid.ratio, W, h, Y);
  /* relaxation: each face goes part of the way (a convex combination of two increasing face
     sets increases) */
  if (relax < 1)
    for (PetscInt i = 1; i < N; i++) Y[i] = X[i] + relax * (Y[i] - X[i]);
  PetscCall(PICGridSetFacesInternal(pic, Y));
  PetscFunctionReturn(0);
}

/* The adaptive grid's start: adapted to the scene's initial state sampled at the cell centres,
   a few times over (each pass sees the sharper resolution of the last) */
static PetscErrorCode AdaptToInitialState(PIC pic)
{
  const PetscInt N = pic->cells;
  PetscReal     *x, *rho, *u, *e, *p;

  PetscFunctionBegin;
  PetscCall(PetscMalloc5(N, &x, N, &rho, N, &u, N, &e, N, &p));
  for (PetscInt it = 0; it < 8; it++) {
    for (PetscInt c = 0; c < N; c++) x[c] = 0.5 * (pic->xf[c] + pic->xf[c + 1]);
    PetscCall(PICSceneInitialState(pic, N, x, rho, u, e, NULL));
    /* rho e stands for the pressure (the EOS is not needed before set-up) */
    for (PetscInt c = 0; c < N; c++) p[c] = rho[c] * e[c];
    PetscCall(Regrid(pic, rho, p, NULL, 1.0)); /* the start is adapted all the way */
  }
  PetscCall(PetscFree5(x, rho, u, e, p));
  PetscFunctionReturn(0);
}

/* The faces at set-up, once the cell count is known */
PetscErrorCode PICGridBuildFaces(PIC pic)
{
  const PetscInt  N = pic->cells;
  const PetscReal L = pic->xmax - pic->xmin;

  PetscFunctionBegin;
  /* a cell must hold many distinct positions: at 1e-10 of |x| a cell is about 4.5e5 doubles wide
     (a domain [1e16, 1e16 + 2] of 20 cells had cells narrower than the spacing of doubles there,
     faces that coincide and a run that ended with nonsense and exit status 0) */
  PetscCheck(L / N >= 1e-10 * PetscMax(PetscAbsReal(pic->xmin), PetscAbsReal(pic->xmax)), PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE,
             "the domain [%.17g, %.17g] with %" PetscInt_FMT " cells has cells %g wide, below 1e-10 of the domain's |x| (%g): positions there cannot resolve a cell; shift the domain (-pic_domain) toward 0 or use fewer cells",
             (double)pic->xmin, (double)pic->xmax, N, (double)(L / N), (double)PetscMax(PetscAbsReal(pic->xmin), PetscAbsReal(pic->xmax)));
  pic->h       = L / N;
  pic->hinv    = 1.0 / pic->h;
  pic->uniform = (PetscBool)(pic->gridtype == PIC_GRID_UNIFORM);
  PetscCall(GridAlloc(pic));
  if (pic->gridtype == PIC_GRID_STRETCHED && pic->grid.nuserfaces) {
    PetscCheck(pic->grid.nuserfaces == N + 1, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_SIZ, "the grid's face table has %" PetscInt_FMT " faces (%" PetscInt_FMT " cells), but the grid has %" PetscInt_FMT " cells (-pic_da_grid_x): give one or the other", pic->grid.nuserfaces, pic->grid.nuserfaces - 1, N);
    {
      const PetscReal f0 = pic->grid.userfaces[0], fN = pic->grid.userfaces[N], tol = 1e-12 * L;
      PetscReal       hmin = PETSC_MAX_REAL, hmax = 0;
      PetscCheck(PetscAbsReal(f0 - pic->xmin) <= tol && PetscAbsReal(fN - pic->xmax) <= tol, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_INCOMP, "the grid's face table spans [%.10g, %.10g] but the domain is [%.10g, %.10g]: give faces from xmin to xmax, or -pic_domain %.10g,%.10g", (double)f0, (double)fN, (double)pic->xmin, (double)pic->xmax, (double)f0, (double)fN);
      for (PetscInt c = 0; c < N; c++) {
        hmin = PetscMin(hmin, pic->grid.userfaces[c + 1] - pic->grid.userfaces[c]);
        hmax = PetscMax(hmax, pic->grid.userfaces[c + 1] - pic->grid.userfaces[c]);
      }
      /* as for -pic_grid_stretch: beyond this the narrowest cell's time step is round-off */
      PetscCheck(hmax <= 1e12 * hmin, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "the grid's face table has cells from %g to %g wide: the widest may be at most 1e12 times the narrowest", (double)hmin, (double)hmax);
    }
    PetscCall(PICGridSetFacesInternal(pic, pic->grid.userfaces));
  } else if (pic->gridtype == PIC_GRID_STRETCHED) {
    /* widths h_0 r^c: h_0 = L (r - 1)/(r^N - 1) */
    const PetscReal r = pic->grid.stretch;
    PetscReal       s = 0, hc = 1;
    pic->xf[0] = 0;
    for (PetscInt c = 0; c < N; c++, hc *= r) pic->xf[c + 1] = (s += hc);
    for (PetscInt c = 1; c < N; c++) pic->xf[c] = pic->xmin + L * (pic->xf[c] / s);
    PetscCall(PICGridSetFacesInternal(pic, pic->xf));
  } else {
    for (PetscInt c = 0; c <= N; c++) pic->xf[c] = pic->xmin + c * pic->h;
    PetscCall(PICGridSetFacesInternal(pic, pic->xf));
    if (pic->gridtype == PIC_GRID_ADAPTIVE) PetscCall(AdaptToInitialState(pic));
  }
  PetscFunctionReturn(0);
}

/*
   PICGridAdaptStep - after step number step: every -pic_grid_interval steps, the adaptive grid's
   regrid (new faces from the cell state, particles to the owners of their new cells), the
   splitting and merging of particles (-pic_ppc_min/-pic_ppc_max, on any grid), and the new
   deposit and cell state. Collective.
*/
PetscErrorCode PICGridAdaptStep(PIC pic, PetscInt step)
{
  MPI_Comm       comm = PetscObjectComm((PetscObject)pic);
  const PetscInt N    = pic->cells;
  PetscBool      regrid, resample, changed = PETSC_FALSE;

  PetscFunctionBegin;
  regrid   = (PetscBool)(pic->gridtype == PIC_GRID_ADAPTIVE);
  resample = (PetscBool)(pic->ppcmin > 0 || pic->ppcmax > 0);
  if (!pic->sw || !(regrid || resample) || step % pic->grid.interval) PetscFunctionReturn(0);
  PetscCall(PetscLogStagePush(PIC_StageRegrid));
  if (regrid) {
    const PetscInt   xm = pic->xm;
    PetscMPIInt      size, *cnt, *dsp;
    const PetscReal *sg;
    PetscReal       *loc, *all, *rho, *p, *np;
    PetscInt64      *nc;
    PetscCall(PetscLogEventBegin(PIC_Regrid, 0, 0, 0, 0));
    PetscCallMPI(MPI_Comm_size(comm, &size));
    PetscCall(PetscMalloc5(size, &cnt, size, &dsp, 3 * xm, &loc, 6 * N, &all, xm, &nc));
    rho = all + 3 * N; /* the gathered triples, then the three arrays of them */
    p   = rho + N;
    np  = p + N;
    for (PetscMPIInt r = 0; r < size; r++) {
      cnt[r] = (PetscMPIInt)(3 * (pic->ranges[r + 1] - pic->ranges[r]));
      dsp[r] = (PetscMPIInt)(3 * pic->ranges[r]);
    }
    /* density, pressure and particle count of all cells on every rank, in one message: every
       rank places the same faces */
    PetscCall(PICParticlesCountPerCell(pic, nc));
    PetscCall(VecGetArrayRead(pic->state, &sg));
    for (PetscInt i = 0; i < xm; i++) {
      loc[3 * i]     = sg[i * PIC_NF + PIC_F_RHO];
      loc[3 * i + 1] = sg[i * PIC_NF + PIC_F_P];
      loc[3 * i + 2] = (PetscReal)nc[i];
    }
    PetscCall(VecRestoreArrayRead(pic->state, &sg));
    PetscCallMPI(MPI_Allgatherv(loc, (PetscMPIInt)(3 * xm), MPIU_REAL, all, cnt, dsp, MPIU_REAL, comm));
    for (PetscInt c = 0; c < N; c++) {
      rho[c] = all[3 * c];
      p[c]   = all[3 * c + 1];
      np[c]  = all[3 * c + 2];
    }
    PetscCall(Regrid(pic, rho, p, np, pic->grid.relax));
    PetscCall(PetscFree5(cnt, dsp, loc, all, nc));
    PetscCall(PICGridSetCoordinates(pic));
    /* particles whose new cell another rank owns go there; the arrivals are sorted in */
    if (size > 1) {
      PetscCall(PICParticlesMoveToOwners(pic));
      PetscCall(PICParticlesSortIfNeeded(pic));
    }
    pic->diag.nregrid++;
    changed = PETSC_TRUE;
    PetscCall(PetscLogEventEnd(PIC_Regrid, 0, 0, 0, 0));
  }
  if (resample) {
    PetscBool did;
    PetscCall(PICParticlesResample(pic, &did));
    if (did) changed = PETSC_TRUE;
  }
  if (changed) {
    /* the cell state of the new cells (or of the resampled particles), and its CFL bound */
    PetscCall(PICParticlesDeposit(pic));
    PetscCall(PICStateFromAccumulators(pic));
  }
  PetscCall(PetscLogStagePop());
  PetscFunctionReturn(0);
}

/*@
   PICSetGridType - how the faces are placed: uniform, stretched or adaptive (-pic_grid)

   Logically Collective

   Level: intermediate

.seealso: PICGridType, PICSetGridFaces(), PICGetGridFaces()
@*/
PetscErrorCode PICSetGridType(PIC pic, PICGridType type)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscCheck(!pic->setupcalled, PetscObjectComm((PetscObject)pic), PETSC_ERR_ORDER, "PICSetGridType() must come before PICSetUp()");
  PetscCheck(type >= PIC_GRID_UNIFORM && type <= PIC_GRID_ADAPTIVE, PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_OUTOFRANGE, "grid type %d is out of range: uniform, stretched or adaptive", (int)type);
  pic->gridtype = type;
  PetscFunctionReturn(0);
}

/*@
   PICSetGridFaces - a stretched grid with the given faces (-pic_grid_faces reads them from a
   file): n + 1 increasing positions from xmin to xmax for n cells

   Logically Collective (the same faces on every rank)

   Level: intermediate

.seealso: PICSetGridType(), PICGetGridFaces()
@*/
PetscErrorCode PICSetGridFaces(PIC pic, PetscInt n, const PetscReal faces[])
{
  MPI_Comm comm;

  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  comm = PetscObjectComm((PetscObject)pic);
  PetscCheck(!pic->setupcalled, comm, PETSC_ERR_ORDER, "PICSetGridFaces() must come before PICSetUp()");
  PetscCheck(n >= 2, comm, PETSC_ERR_ARG_OUTOFRANGE, "the grid's face table gives %" PetscInt_FMT " cells: need at least 2 (3 faces)", n);
  {
    /* a table read for -pic_grid_faces is named by its file */
    char what[PETSC_MAX_PATH_LEN + 32] = "the grid's";
    if (pic->grid.file[0]) PetscCall(PetscSNPrintf(what, sizeof(what), "-pic_grid_faces '%s':", pic->grid.file));
    for (PetscInt i = 0; i < n; i++)
      PetscCheck(faces[i + 1] > faces[i], comm, pic->grid.file[0] ? PETSC_ERR_FILE_UNEXPECTED : PETSC_ERR_ARG_OUTOFRANGE, "%s face %" PetscInt_FMT " (x = %.10g) is not to the right of face %" PetscInt_FMT " (x = %.10g): the faces must increase", what, i + 1, (double)faces[i + 1], i, (double)faces[i]);
  }
  PetscCall(PetscFree(pic->grid.userfaces));
  PetscCall(PetscMalloc1(n + 1, &pic->grid.userfaces));
  PetscCall(PetscArraycpy(pic->grid.userfaces, faces, n + 1));
  pic->grid.nuserfaces = n + 1;
  pic->gridtype        = PIC_GRID_STRETCHED;
  pic->cells           = n;
  PetscFunctionReturn(0);
}

/*@C
   PICGetGridFaces - the faces of the grid, the same on every rank: cell c is [faces[c], faces[c+1])

   Not Collective

   Output Parameters:
+  n - the number of cells (n + 1 faces)
-  faces - the faces (owned by the object; valid until the next regrid)

   Notes:
   Before the grid exists (PICSetUp()) n is 0 and faces NULL.

   Level: intermediate
@*/
PetscErrorCode PICGetGridFaces(PIC pic, PetscInt *n, const PetscReal *faces[])
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  if (n) *n = pic->xf ? pic->cells : 0;
  if (faces) *faces = pic->xf;
  PetscFunctionReturn(0);
}

/*@
   PICGetGridType - the grid type (-pic_grid). Not Collective. Level: intermediate
@*/
PetscErrorCode PICGetGridType(PIC pic, PICGridType *type)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  *type = pic->gridtype;
  PetscFunctionReturn(0);
}

/*@
   PICGetGridCounts - regrids done, particles split and merges done (over all ranks). Not
   Collective. Level: intermediate
@*/
PetscErrorCode PICGetGridCounts(PIC pic, PetscInt *nregrid, PetscInt64 *nsplit, PetscInt64 *nmerge)
{
  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  if (nregrid) *nregrid = pic->diag.nregrid;
  if (nsplit) *nsplit = pic->diag.nsplit;
  if (nmerge) *nmerge = pic->diag.nmerge;
  PetscFunctionReturn(0);
}
