/*
   The particle method (the built-in classic and individual schemes, and any scheme made with
   PICSchemeSetParticleMethod()): its data, its operations, the swarm and its fields, the
   particles of the scene, the conservation totals.

   PETSc 3.18's DMSwarm PIC path does not work with a 1D DMDA (point location, insertion,
   sorting and projection all fail or lose particles in 1D). picgas therefore uses a
   DMSWARM_BASIC swarm, locates particles itself (one multiply on the uniform grid), deposits
   into a ghosted DMDA vector that DMLocalToGlobal sums, and migrates with its own exchange
   (migrate.c). The step: euler.c (the Eulerian stage on the grid), pass.c (the fused particle
   pass), migrate.c, sort.c, resample.c; the checkpoint's particles: checkpoint.c. The pieces a
   scheme is built from are exported, with their manual pages in <picgas/private/particleimpl.h>.
*/
#include "../../picimpl.h"
#include <petscviewerhdf5.h>

static const char *const PIC_FIELD_M = "m", *const PIC_FIELD_U = "u", *const PIC_FIELD_E = "e", *const PIC_FIELD_RHO = "rho";

PetscErrorCode PICParticlesGetFields(PIC pic, PICFields *f)
{
  PetscFunctionBegin;
  PetscCall(DMSwarmGetField(pic->sw, DMSwarmPICField_coor, NULL, NULL, (void **)&f->x));
  PetscCall(DMSwarmGetField(pic->sw, PIC_FIELD_M, NULL, NULL, (void **)&f->m));
  PetscCall(DMSwarmGetField(pic->sw, PIC_FIELD_U, NULL, NULL, (void **)&f->u));
  PetscCall(DMSwarmGetField(pic->sw, PIC_FIELD_E, NULL, NULL, (void **)&f->e));
  f->rho = NULL;
  if (PICGetParticleMethod(pic)->individual) PetscCall(DMSwarmGetField(pic->sw, PIC_FIELD_RHO, NULL, NULL, (void **)&f->rho));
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
  if (PICGetParticleMethod(pic)->individual) PetscCall(DMSwarmRegisterPetscDatatypeField(pic->sw, PIC_FIELD_RHO, 1, PETSC_REAL));
  PetscCall(DMSwarmFinalizeFieldRegister(pic->sw));
  PetscFunctionReturn(0);
}

/* Create the swarm with the fields the scheme needs, and ppc particles per owned cell, evenly
   spaced, carrying the scene's initial state at their positions. Cells where the scene's
   density is zero get no particles (vacuum). */
PetscErrorCode PICParticlesCreate(PIC pic)
{
  MPI_Comm    comm = PetscObjectComm((PetscObject)pic);
  PetscInt    nmax = pic->xm * pic->ppc, n = 0, *rank, *mat;
  PetscReal  *x, *rho, *u, *e;
  PetscInt64 *pid;
  PICFields   f;
  PetscMPIInt r;

  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(comm, &r));
  PetscCall(PICParticlesCreateSwarm(pic));

  PetscCall(PetscMalloc5(nmax, &x, nmax, &rho, nmax, &u, nmax, &e, nmax, &mat));
  for (PetscInt i = 0; i < pic->xm; i++)
    for (PetscInt j = 0; j < pic->ppc; j++) x[i * pic->ppc + j] = PICCellPoint(pic, pic->xs + i, (j + 0.5) / pic->ppc);
  PetscCall(PICSceneInitialState(pic, nmax, x, rho, u, e, mat));
  for (PetscInt k = 0; k < nmax; k++) {
    PetscCheck(rho[k] >= 0 && e[k] >= 0 && !PetscIsInfOrNanReal(u[k]), PETSC_COMM_SELF, PETSC_ERR_USER_INPUT,
               "scene '%s' gave an invalid initial state at x = %g (rho %g, u %g, e %g): need rho >= 0, e >= 0, finite u", pic->scene.name, (double)x[k], (double)rho[k], (double)u[k], (double)e[k]);
    if (rho[k] > 0) n++;
  }
  PetscCall(DMSwarmSetLocalSizes(pic->sw, n, PICSwarmBuffer(pic)));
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
  /* each particle's material in the top byte of its pid (0 with one gas) */
  PetscCall(DMSwarmGetField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
  n = 0;
  for (PetscInt k = 0; k < nmax; k++)
    if (rho[k] > 0) pid[n++] = (PetscInt64)mat[k] << PIC_MATERIAL_SHIFT;
  PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
  PetscCall(PetscFree5(x, rho, u, e, mat));
  PetscCall(PICParticlesNumberIds(pic));
  PetscFunctionReturn(0);
}

/* Every particle's id in the global order of position (src/picimpl.h): MPI_Exscan of the rank's
   count, then its particles by position (the ranks own the cells in order along x, and every
   particle is in an owned cell). The particles are not moved: a restart that numbers them afresh
   continues the run as it would without ids. The main counter continues after them. A
   particle's material (the top byte, with several materials) is kept. */
PetscErrorCode PICParticlesNumberIds(PIC pic)
{
  MPI_Comm           comm = PetscObjectComm((PetscObject)pic);
  PICParticleMethod *pm   = PICGetParticleMethod(pic);
  PetscInt           n;
  PetscInt64         loc, off = 0, tot, *pid;
  PetscReal         *x;
  PetscBool          sorted = PETSC_TRUE;
  PetscMPIInt        rank;

  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCall(DMSwarmGetLocalSize(pic->sw, &n));
  loc = n;
  PetscCallMPI(MPI_Exscan(&loc, &off, 1, MPIU_INT64, MPI_SUM, comm));
  if (!rank) off = 0; /* MPI_Exscan leaves rank 0's undefined */
  PetscCall(MPIU_Allreduce(&loc, &tot, 1, MPIU_INT64, MPI_SUM, comm));
  PetscCheck(tot <= PIC_ID_LEFT, comm, PETSC_ERR_SUP, "%lld particles have more ids than the 2^51 main particle ids: use fewer particles", (long long)tot);
  PetscCall(DMSwarmGetField(pic->sw, DMSwarmPICField_coor, NULL, NULL, (void **)&x));
  PetscCall(DMSwarmGetField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
  for (PetscInt k = 1; k < n && sorted; k++) sorted = (PetscBool)(x[k - 1] <= x[k]);
  if (sorted) { /* the set-up's particles, and a sorted checkpoint's: no permutation */
    for (PetscInt k = 0; k < n; k++) pid[k] = PICParticleWithId(pic, pid[k], off + k);
  } else {
    PetscInt *perm;
    PetscCall(PetscMalloc1(n, &perm)); /* once, at a restart from a checkpoint without ids */
    for (PetscInt k = 0; k < n; k++) perm[k] = k;
    PetscCall(PetscSortRealWithPermutation(n, x, perm));
    for (PetscInt j = 0; j < n; j++) pid[perm[j]] = PICParticleWithId(pic, pid[perm[j]], off + j);
    PetscCall(PetscFree(perm));
  }
  PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
  PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmPICField_coor, NULL, NULL, (void **)&x));
  pm->ids.next      = tot;
  pm->ids.inflow[0] = pm->ids.inflow[1] = 0;
  PetscFunctionReturn(0);
}

/* Total mass sum m_k and total energy sum m_k (e_k + u_k^2/2) over all particles. Collective. */
PetscErrorCode PICParticlesTotals(PIC pic, PetscReal *mass, PetscReal *energy)
{
  PICFields f;
  PetscInt  n;
  PetscReal loc[4] = {0, 0, 0, 0};
  MPI_Comm  comm   = PetscObjectComm((PetscObject)pic);

  PetscFunctionBegin;
  PetscCall(DMSwarmGetLocalSize(pic->sw, &n));
  PetscCall(PICParticlesGetFields(pic, &f));
  for (PetscInt k = 0; k < n; k++) {
    PICNeumaierAdd(&loc[0], &loc[1], f.m[k]);
    PICNeumaierAdd(&loc[2], &loc[3], f.m[k] * (f.e[k] + 0.5 * f.u[k] * f.u[k]));
  }
  PetscCall(PICParticlesRestoreFields(pic, &f));
  {
    PetscReal tot[2];
    PetscCall(PICSumInRankOrder(comm, 2, loc, tot, NULL));
    if (mass) *mass = tot[0];
    if (energy) *energy = tot[1];
  }
  PetscFunctionReturn(0);
}

/*
   The geometric consistency of the individual scheme's particles: their own volumes V_k =
   m_k/rho_k against the space they fill. Over the whole domain, the total particle volume and
   the length of the cells that hold gas (the domain's length without vacuum: on a closed domain
   it stays the domain's length; through open ends gas leaves and enters with its particles, so
   the balance is the same); cell by cell, the mean and the largest |sum_{k in i} V_k / h_i - 1|
   over the cells that hold particles. Collective; the particles are in their owned cells (after
   a step). Compensated sums, so that the rank count changes only the last bits.
*/
PetscErrorCode PICParticlesVolumes(PIC pic, PetscReal *volume, PetscReal *length, PetscReal *mean, PetscReal *max)
{
  PICFields   f;
  PetscInt    n, xs = pic->xs, xm = pic->xm, ncell = 0;
  PetscReal  *cv, loc[6] = {0, 0, 0, 0, 0, 0}, lmax = 0, gmax;
  PetscReal  *all;
  PetscMPIInt size;
  MPI_Comm    comm = PetscObjectComm((PetscObject)pic);

  PetscFunctionBegin;
  PetscCheck(PICGetParticleMethod(pic)->individual, comm, PETSC_ERR_ARG_WRONGSTATE, "scheme '%s' has no particle densities, hence no particle volumes", pic->scheme.name);
  PetscCall(DMSwarmGetLocalSize(pic->sw, &n));
  PetscCall(PetscCalloc1(2 * xm, &cv)); /* on demand (summary, output, view), not per step */
  PetscCall(PICParticlesGetFields(pic, &f));
  for (PetscInt k = 0, g = 0; k < n; k++) {
    const PetscReal V = f.m[k] / f.rho[k];
    PetscInt        l;
    PICNeumaierAdd(&loc[0], &loc[1], V);
    l = (g = PICCellOfGridNear(pic, f.x[k], g)) - xs;
    if (l >= 0 && l < xm) PICNeumaierAdd(&cv[2 * l], &cv[2 * l + 1], V);
  }
  PetscCall(PICParticlesRestoreFields(pic, &f));
  for (PetscInt l = 0; l < xm; l++) {
    const PetscReal V = cv[2 * l] + cv[2 * l + 1], h = pic->hw[xs + l];
    if (!(V > 0)) continue;
    {
      const PetscReal mis = PetscAbsReal(V / h - 1.0);
      PICNeumaierAdd(&loc[2], &loc[3], h);
      PICNeumaierAdd(&loc[4], &loc[5], mis);
      lmax = PetscMax(lmax, mis);
      ncell++;
    }
  }
  PetscCall(PetscFree(cv));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCall(PetscMalloc1(7 * size, &all));
  {
    PetscReal mine[7] = {loc[0], loc[1], loc[2], loc[3], loc[4], loc[5], (PetscReal)ncell};
    PetscCallMPI(MPI_Allgather(mine, 7, MPIU_REAL, all, 7, MPIU_REAL, comm));
  }
  PetscCall(MPIU_Allreduce(&lmax, &gmax, 1, MPIU_REAL, MPIU_MAX, comm));
  {
    PetscReal s[6] = {0, 0, 0, 0, 0, 0}, cells = 0;
    for (PetscMPIInt r = 0; r < size; r++) {
      for (PetscInt q = 0; q < 3; q++) {
        PICNeumaierAdd(&s[2 * q], &s[2 * q + 1], all[7 * r + 2 * q]);
        PICNeumaierAdd(&s[2 * q], &s[2 * q + 1], all[7 * r + 2 * q + 1]);
      }
      cells += all[7 * r + 6];
    }
    if (volume) *volume = s[0] + s[1];
    if (length) *length = s[2] + s[3];
    if (mean) *mean = cells > 0 ? (s[4] + s[5]) / cells : 0.0;
    if (max) *max = gmax;
  }
  PetscCall(PetscFree(all));
  PetscFunctionReturn(0);
}

/*
   The per-step buffers of the method, before the set-up or the load of a checkpoint: with more
   than one rank the neighbours particles move to and the list of those that leave; at an open
   end the list of particles that leave the domain
*/
PetscErrorCode PICParticleMethodBuffers(PIC pic)
{
  MPI_Comm    comm = PetscObjectComm((PetscObject)pic);
  PetscMPIInt size;

  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  if (size > 1) {
    PetscMPIInt rank, l, r;
    PetscCallMPI(MPI_Comm_rank(comm, &rank));
    l                 = rank > 0 ? rank - 1 : (pic->bc[0] == PIC_BC_PERIODIC ? size - 1 : MPI_PROC_NULL);
    r                 = rank < size - 1 ? rank + 1 : (pic->bc[1] == PIC_BC_PERIODIC ? 0 : MPI_PROC_NULL);
    PICMig(pic)->nnbr = 0;
    if (l != MPI_PROC_NULL) PICMig(pic)->nbr[PICMig(pic)->nnbr++] = l;
    if (r != MPI_PROC_NULL && r != l) PICMig(pic)->nbr[PICMig(pic)->nnbr++] = r;
    PICMig(pic)->nleaversmax = 4 * pic->ppc;
    PetscCall(PetscMalloc1(PICMig(pic)->nleaversmax, &PICMig(pic)->leavers));
  }
  for (PetscInt side = 0; side < 2; side++) {
    if ((pic->bc[side] == PIC_BC_OUTFLOW || pic->bc[side] == PIC_BC_INFLOW) && !PICMig(pic)->removed) {
      PICMig(pic)->nremovedmax = 4 * pic->ppc;
      PetscCall(PetscMalloc1(PICMig(pic)->nremovedmax, &PICMig(pic)->removed));
    }
  }
  PetscFunctionReturn(0);
}

/* The individual scheme's rules at set-up (manual page: <picgas/private/particleimpl.h>) */
PetscErrorCode PICParticleRulesCheck(PIC pic)
{
  MPI_Comm comm = PetscObjectComm((PetscObject)pic);
  char     opt[256], opt2[256];

  PetscFunctionBegin;
  if (PICGetParticleMethod(pic)->individual) {
    /* the default rules adapt to what can use them: a registered equation of state has the mass
       average (the volume average is a stiffened gas's), and the volume and relax exchanges need
       the volume average (chosen rules that do not fit are errors, below) */
    if (!pic->eos.stiffened && !pic->pavgset) pic->pavg = PIC_PRESSURE_MASS;
    if (pic->pavg == PIC_PRESSURE_MASS && !pic->exchset) pic->exch = PIC_EXCHANGE_MASS;
    /* a registered kernel without a derivative: the cell's volume ratio, the jacobian of linear interpolation */
    if (pic->dupd.kind == PIC_DUPD_JACOBIAN && pic->interp.kind == PIC_KERNEL_ARRAY && !pic->interp.dfn && !pic->dupdset) {
      PetscCall(PICSetDensityUpdateType(pic, "volume"));
      pic->dupdset = PETSC_FALSE;
    }
    PetscCall(PICGetOptionName(pic, "-pic_density_update", opt, sizeof(opt)));
    PetscCall(PICGetOptionName(pic, "-pic_interp", opt2, sizeof(opt2)));
    PetscCheck(!(pic->dupd.kind == PIC_DUPD_JACOBIAN && pic->interp.kind == PIC_KERNEL_ARRAY && !pic->interp.dfn), comm, PETSC_ERR_ARG_INCOMP, "%s jacobian needs the derivative of the velocity that moves the particles, and the registered interpolation %s %s has none (its create routine gives one with PICInterpolationSetDerivative()); with it use %s exp or volume", opt, opt2, pic->interp.name, opt);
    PetscCall(PICGetOptionName(pic, "-pic_pressure_average", opt, sizeof(opt)));
    PetscCall(PICGetOptionName(pic, "-pic_eos", opt2, sizeof(opt2)));
    {
      char ex[256];
      PetscCall(PICGetOptionName(pic, "-pic_energy_exchange", ex, sizeof(ex)));
      PetscCheck(pic->exch == PIC_EXCHANGE_MASS || pic->pavg == PIC_PRESSURE_VOLUME, comm, PETSC_ERR_ARG_INCOMP, "%s %s shares a cell's energy by the particle volumes, whose sum per cell the deposit keeps for the volume average of the pressures only: it needs %s volume (or use %s mass)", ex, PICEnergyExchanges[pic->exch], opt, ex);
    }
    PetscCheck(pic->pavg == PIC_PRESSURE_MASS || pic->eos.stiffened, comm, PETSC_ERR_SUP, "%s volume needs a stiffened-gas equation of state (%s ideal or stiffened), whose volume average is (gamma - 1) sum m_k e_k / sum V_k - gamma pinf; %s %s is a registered one: use %s mass", opt, opt2, opt2, pic->eos.name, opt);
  } else PetscCall(PICDensityRulesCheckUnused(pic, "one density per cell")); /* the classic scheme */
  PetscFunctionReturn(0);
}

/* The particle schemes' check: the rules, the memory, the particle pass's instruction set */
static PetscErrorCode PICParticleSchemeCheck(PIC pic)
{
  PetscFunctionBegin;
  PetscCall(PICParticleRulesCheck(pic));
  PetscCall(PICCheckMemory(pic, PICGetParticleMethod(pic)->nfields));
  PetscCall(PICParticlePassISA(pic, NULL)); /* a PICGAS_ISA that cannot run: an error at set-up */
  PetscFunctionReturn(0);
}

/* The particle schemes' set-up: the buffers, the swarm, the first deposit and cell state */
static PetscErrorCode PICParticleSchemeSetUp(PIC pic)
{
  PetscFunctionBegin;
  PetscCall(PICParticleMethodBuffers(pic));
  PetscCall(PICParticlesCreate(pic));
  PetscCall(PICParticlesDeposit(pic));
  PetscCall(PICStateFromAccumulators(pic));
  PetscFunctionReturn(0);
}

/* The particle schemes' completion of a step: the particle pass (with the deposit for the
   next step inside it), the sum of the ghost deposits, the new cell state */
static PetscErrorCode PICParticleSchemeFinish(PIC pic, PetscReal tau)
{
  PetscFunctionBegin;
  PetscCall(PICParticleStage(pic, tau));
  pic->mat.stepped = PETSC_TRUE; /* the cell state's mixed-cell rules that act once per step (materials.c) */
  PetscCall(PetscLogStagePush(PIC_StageDeposit));
  PetscCall(PICParticlesReduce(pic));
  PetscCall(PetscLogStagePop());
  PetscCall(PICStateFromAccumulators(pic));
  PetscFunctionReturn(0);
}

/* After a step: every -pic_grid_interval steps the adaptive grid's new faces, splitting and
   merging of particles, their new cell state and CFL bound; every -pic_balance_interval steps
   the repartition of the cells by particle count (the local CFL bounds stay, so their minimum,
   the next step, is the same) */
static PetscErrorCode PICParticleSchemePostStep(PIC pic, PetscInt step)
{
  PetscFunctionBegin;
  PetscCall(PICGridAdaptStep(pic, step));
  PetscCall(PICBalanceStep(pic, step));
  PetscFunctionReturn(0);
}

/* the particles in the HDF5 output: bytes and datasets (manual page: <picgas/private/particleimpl.h>) */
PetscErrorCode PICParticlesOutputSize(PIC pic, PetscInt64 *bytes, PetscInt *nd)
{
  const PetscInt nf = PICGetParticleMethod(pic)->nfields;
  PetscInt       np;

  PetscFunctionBegin;
  PetscCall(DMSwarmGetSize(pic->sw, &np));
  *nd += nf + (pic->particleids ? 1 : 0);
  *bytes += 8 * (PetscInt64)(nf + (pic->particleids ? 1 : 0)) * np;
  PetscFunctionReturn(0);
}

/* The particles' ids as the dataset path of the open viewer (the final output's /particles/id,
   the series' id record): unsigned 64-bit integers in the order of the fields, rank by rank (a
   Vec would make them doubles); with several materials without the material in the pid's top
   byte. Collective. */
PetscErrorCode PICParticlesWriteIds(PIC pic, PetscViewer v, const char path[])
{
  PetscInt64    *pid, *ids = NULL;
  PetscInt       n;
  PetscErrorCode ierr;

  PetscFunctionBegin;
  PetscCall(DMSwarmGetLocalSize(pic->sw, &n));
  PetscCall(DMSwarmGetField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
  if (pic->mat.n >= 2) {
    ierr = PetscMalloc1(PetscMax(n, 1), &ids);
    if (!ierr)
      for (PetscInt k = 0; k < n; k++) ids[k] = PICParticleId(pid[k]);
  } else ierr = 0;
  if (!ierr) ierr = PICViewerHDF5WriteSlices(v, path, PIC_H5_UINT64, n, ids ? ids : pid);
  PetscCall(DMSwarmRestoreField(pic->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
  PetscCall(PetscFree(ids));
  PetscCall(ierr);
  PetscFunctionReturn(0);
}

/* /particles/x m u e [rho] of the HDF5 output (manual page: <picgas/private/particleimpl.h>) */
PetscErrorCode PICParticlesViewHDF5(PIC pic, PetscViewer v)
{
  static const char *const fields[5] = {DMSwarmPICField_coor, "m", "u", "e", "rho"}, *const names[5] = {"x", "m", "u", "e", "rho"};

  PetscFunctionBegin;
  PetscCall(PetscViewerHDF5PushGroup(v, "/particles"));
  for (PetscInt q = 0; q < PICGetParticleMethod(pic)->nfields; q++) {
    /* one field at a time (each Vec has an array of its own besides the field's); the field
       is given back to the swarm even if the write fails */
    Vec            f;
    PetscErrorCode ierr;
    PetscCall(DMSwarmCreateGlobalVectorFromField(pic->sw, fields[q], &f));
    PetscCall(PetscObjectSetName((PetscObject)f, names[q]));
    /* a swarm Vec viewed plainly asks for a time step; the native viewer writes a 1D dataset */
    ierr = VecViewNative(f, v);
    PetscCall(DMSwarmDestroyGlobalVectorFromField(pic->sw, fields[q], &f));
    PetscCall(ierr);
  }
  PetscCall(PetscViewerHDF5PopGroup(v));
  if (pic->particleids) PetscCall(PICParticlesWriteIds(pic, v, "/particles/id"));
  if (PICGetParticleMethod(pic)->individual) {
    /* the density update, the pressure rule and the particles' geometric consistency */
    PetscReal V, L, mean, max;
    PetscCall(PICParticlesVolumes(pic, &V, &L, &mean, &max));
    PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "density_update", PETSC_STRING, pic->dupd.name));
    PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "pressure_average", PETSC_STRING, PICPressureAverages[pic->pavg]));
    PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "energy_exchange", PETSC_STRING, PICEnergyExchanges[pic->exch]));
    PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "particle_volume", PETSC_REAL, &V));
    PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "gas_length", PETSC_REAL, &L));
    PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "volume_mismatch_mean", PETSC_REAL, &mean));
    PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "volume_mismatch_max", PETSC_REAL, &max));
  }
  PetscFunctionReturn(0);
}

/* -pic_view: the method's settings and grid */
static PetscErrorCode PICParticleSchemeViewSettings(PIC pic, PetscViewer viewer)
{
  const char *isa;

  PetscFunctionBegin;
  PetscCall(PetscViewerASCIIPrintf(viewer, "scheme %s, %s interpolation%s, particles moved with the %s face velocity\n", pic->scheme.name, pic->interp.name, pic->interp.kind == PIC_KERNEL_ARRAY ? " (a registered whole-pass kernel)" : "", PICMoveVelocities[pic->move]));
  if (PICGetParticleMethod(pic)->individual) PetscCall(PetscViewerASCIIPrintf(viewer, "particle densities advanced by %s (%s); cell pressure the %s average of the particles' (%s)\n", pic->dupd.description, pic->dupd.name, PICPressureAverages[pic->pavg], pic->pavg == PIC_PRESSURE_MASS ? "sum m_k p_k / sum m_k, the paper's (21)" : "sum V_k p_k / sum V_k, V_k = m_k/rho_k"));
  if (PICGetParticleMethod(pic)->individual) {
    /* by PICEnergyExchange */
    static const char *const shared[] = {"as the same specific increment (the paper's (17))", "in proportion to the particle volumes (the work p dV on each)", "in proportion to the particle volumes, the particles' pressures relaxed toward the cell's by the shock's share of the work (the quadratic viscosity's)"};
    PetscCall(PetscViewerASCIIPrintf(viewer, "a cell's energy increment shared %s\n", shared[pic->exch]));
  }
  if (pic->uniform) PetscCall(PetscViewerASCIIPrintf(viewer, "%" PetscInt_FMT " cells of width %g, %" PetscInt_FMT " particles per cell, CFL %g\n", pic->cells, (double)pic->h, pic->ppc, (double)pic->cfl));
  else {
    PetscReal lo = PETSC_MAX_REAL, hi = 0;
    for (PetscInt c = 0; pic->hw && c < pic->cells; c++) {
      lo = PetscMin(lo, pic->hw[c]);
      hi = PetscMax(hi, pic->hw[c]);
    }
    PetscCall(PetscViewerASCIIPrintf(viewer, "%" PetscInt_FMT " cells on a %s grid, widths %g to %g (uniform %g), %" PetscInt_FMT " particles per cell at the start, CFL %g\n", pic->cells, PICGridTypes[pic->gridtype], (double)lo, (double)hi, (double)pic->h, pic->ppc, (double)pic->cfl));
    if (pic->gridtype == PIC_GRID_ADAPTIVE)
      PetscCall(PetscViewerASCIIPrintf(viewer, "adaptive grid: regrid every %" PetscInt_FMT " steps, monitor 1 + %g L |grad q|/q (q = rho, p) smoothed %" PetscInt_FMT " times, widths %g to %g of uniform, neighbour ratio <= %g, faces moved %g of the way\n", pic->grid.interval, (double)pic->grid.alpha, pic->grid.smooth, (double)pic->grid.minwidth, (double)pic->grid.maxwidth, (double)pic->grid.ratio, (double)pic->grid.relax));
  }
  PetscCall(PICParticlePassISA(pic, &isa));
  PetscCall(PetscViewerASCIIPrintf(viewer, "particle pass: %s\n", isa));
  if (pic->ppcmin || pic->ppcmax) PetscCall(PetscViewerASCIIPrintf(viewer, "particles per cell kept within [%" PetscInt_FMT ", %" PetscInt_FMT "] by splitting and merging every %" PetscInt_FMT " steps\n", pic->ppcmin, pic->ppcmax, pic->grid.interval));
  PetscFunctionReturn(0);
}

/* -pic_view: the settings, the swarm's fields as registered (ours and DMSwarm's id and rank),
   the balancer (manual page: <picgas/private/particleimpl.h>) */
PetscErrorCode PICParticlesView(PIC pic, PetscViewer viewer)
{
  const char     *names[7] = {DMSwarmPICField_coor, "m", "u", "e", "rho", DMSwarmField_pid, DMSwarmField_rank}, *label[7] = {"x", "m", "u", "e", "rho", "id", "rank"};
  const PetscBool indiv = PICGetParticleMethod(pic)->individual;
  PetscInt        n, stored = 0, nf = PICGetParticleMethod(pic)->nfields;
  char            list[256] = "";

  PetscFunctionBegin;
  PetscCall(PICParticleSchemeViewSettings(pic, viewer));
  if (!pic->sw) PetscFunctionReturn(0);
  PetscCall(DMSwarmGetSize(pic->sw, &n));
  for (PetscInt q = 0; q < 7; q++) {
    PetscInt      bs;
    PetscDataType type;
    size_t        sz, len;
    void         *a;
    if (q == 4 && !indiv) continue;
    PetscCall(DMSwarmGetField(pic->sw, names[q], &bs, &type, &a));
    PetscCall(DMSwarmRestoreField(pic->sw, names[q], &bs, &type, &a));
    PetscCall(PetscDataTypeGetSize(type, &sz));
    stored += bs * (PetscInt)sz;
    PetscCall(PetscStrlen(list, &len));
    PetscCall(PetscSNPrintf(list + len, sizeof(list) - len, "%s%s %d", len ? ", " : "", label[q], (int)(bs * sz)));
  }
  PetscCall(PetscViewerASCIIPrintf(viewer, "%" PetscInt_FMT " particles; bytes per particle: %" PetscInt_FMT " stored (%s), %" PetscInt_FMT " moved per step (reads x m e%s, writes x u e%s)\n", n, stored, list, 2 * (nf - 1) * (PetscInt)sizeof(PetscReal), indiv ? " rho" : "", indiv ? " rho" : ""));
  if (indiv) {
    PetscReal V, L, mean, max;
    PetscCall(PICParticlesVolumes(pic, &V, &L, &mean, &max));
    PetscCall(PetscViewerASCIIPrintf(viewer, "particle volumes m_k/rho_k: total %.10g for a gas length %.10g (relative %.3e); per cell |sum V_k/h_i - 1| mean %.3e, max %.3e\n", (double)V, (double)L, L > 0 ? (double)(V / L - 1.0) : 0.0, (double)mean, (double)max));
  }
  if (pic->bal.interval > 0) PetscCall(PetscViewerASCIIPrintf(viewer, "load balance: every %" PetscInt_FMT " steps, repartition the cells by particle count when the largest rank exceeds the mean by %g\n", pic->bal.interval, (double)pic->bal.threshold));
  PetscFunctionReturn(0);
}

/* The method's data of size bytes, zeroed (manual page: <picgas/private/particleimpl.h>) */
PetscErrorCode PICParticleMethodCreate(PIC pic, PetscBool individual, size_t size)
{
  PICParticleMethod *pm;

  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscCheck(!pic->scheme.data, PetscObjectComm((PetscObject)pic), PETSC_ERR_ORDER, "scheme '%s' has data already: the particle method's data are made once, by its create routine", pic->scheme.name);
  PetscCheck(size >= sizeof(PICParticleMethod), PetscObjectComm((PetscObject)pic), PETSC_ERR_ARG_SIZ, "scheme '%s': data of %zu bytes cannot hold the particle method's (%zu bytes): a scheme's own data begin with a PICParticleMethod", pic->scheme.name, size, sizeof(PICParticleMethod));
  PetscCall(PetscMalloc(size, &pm));
  PetscCall(PetscMemzero(pm, size));
  pm->individual   = individual;
  pm->nfields      = individual ? 5 : 4;
  pic->scheme.data = pm;
  PetscFunctionReturn(0);
}

/* The method's buffers and the whole data (manual page: <picgas/private/particleimpl.h>) */
PetscErrorCode PICParticleMethodDestroy(PIC pic)
{
  PICParticleMethod *pm = PICGetParticleMethod(pic);

  PetscFunctionBegin;
  if (!pm) PetscFunctionReturn(0);
  PetscCall(PICParticlesCheckpointRelease(pic));
  PetscCall(PetscFree(pm->vbuf));
  PetscCall(PetscFree(pm->dvbuf));
  PetscCall(PetscFree(pm->pbuf));
  PetscCall(PetscFree(pm->blend));
  PetscCall(PetscFree(pm->mig.removed));
  PetscCall(PetscFree(pm->mig.leavers));
  for (PetscInt q = 0; q < 2; q++) {
    PetscCall(PetscFree(pm->mig.sendbuf[q]));
    PetscCall(PetscFree(pm->mig.recvbuf[q]));
  }
  PetscCall(PetscFree(pic->scheme.data));
  PetscFunctionReturn(0);
}

/*@
   PICSchemeSetParticleMethod - makes the scheme the particle-in-cell method (what the built-in
   classic and individual schemes are): the Eulerian stage (6)-(10) on the grid, then one fused
   pass over the particles (17), (18), (25), the move and the deposit (19)-(22); called by a
   scheme's create routine. It creates the method's data (pic->scheme.data, PICParticleMethod
   of <picgas/private/picimpl.h>, with PICParticleMethodCreate()) and sets every operation of
   the scheme from the method's pieces (listed in that header).

   Logically Collective

   Input Parameters:
+  pic - the object
-  individual - PETSC_TRUE: particles carry their own density and the cell pressure is an average
                of the particle pressures (by the rules -pic_density_update, -pic_pressure_average,
                -pic_energy_exchange); PETSC_FALSE: p_i = p(rho_i, e_i)

   Level: advanced

.seealso: PICSchemeRegister(), PICSetSchemeType()
@*/
PetscErrorCode PICSchemeSetParticleMethod(PIC pic, PetscBool individual)
{
  PICSchemeOps *ops = &pic->scheme.ops;

  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscCheck(!pic->scheme.data, PetscObjectComm((PetscObject)pic), PETSC_ERR_ORDER, "scheme '%s' has data already: PICSchemeSetParticleMethod() makes the scheme's data", pic->scheme.name);
  PetscCall(PICParticleMethodCreate(pic, individual, sizeof(PICParticleMethod)));
  ops->check             = PICParticleSchemeCheck;
  ops->setup             = PICParticleSchemeSetUp;
  ops->view              = PICParticlesView;
  ops->outputsize        = PICParticlesOutputSize;
  ops->viewhdf5          = PICParticlesViewHDF5;
  ops->trystep           = PICEulerStage;
  ops->finish            = PICParticleSchemeFinish;
  ops->poststep          = PICParticleSchemePostStep;
  ops->totals            = PICParticlesTotals;
  ops->volumes           = individual ? PICParticlesVolumes : NULL;
  ops->checkpointprepare = PICParticlesCheckpointPrepare;
  ops->checkpointwrite   = PICParticlesCheckpointWrite;
  ops->checkpointrelease = PICParticlesCheckpointRelease;
  ops->checkpointcheck   = PICParticlesCheckpointCheck;
  ops->checkpointload    = PICParticlesCheckpointLoad;
  ops->destroy           = PICParticleMethodDestroy;
  PetscFunctionReturn(0);
}
