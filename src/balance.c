/*
   Load balancing: the cells are repartitioned among the ranks by particle count.

   The grid is split by cells, but the cost of a step is the particle pass, and the gas does
   not stay where it started (in the blast wave it piles up in the right half, and the right
   rank ends with most of the particles). Every -pic_balance_interval steps the ranks compare
   their particle counts; if the largest exceeds the mean by -pic_balance_threshold, the cells
   are split anew so that each rank owns about the same number of particles, a new DMDA is made
   with those ownership ranges (DMDACreate1d with lx), the cell state, the deposit sums and the
   minimum particle energies are copied exactly into its vectors, and the particles go to the
   owners of their cells (src/schemes/pic/migrate.c).

   Nothing of the state changes in a repartition: the next step computes the same cell values
   as it would have on the old partition; only the order in which the deposit sums particles
   (and sums over ranks) differs, so the run equals the unbalanced one to round-off. The step
   number decides when the ranks compare (not a history), and a checkpoint stores the
   partition, so a restart on the same ranks continues bit for bit.
*/
#include "picimpl.h"
#include <petsc/private/tsimpl.h>

/*
   New ownership (cells per rank, lx[size]) that gives every rank about the same number of
   particles, and the largest number a rank would then hold (newmax): rank r starts at the
   cell boundary before which closest to r/size of all particles lie. Each rank counts the
   particles of its own cells; a prefix sum over the ranks and reductions of size values give
   the same split on every rank, without gathering the cell counts anywhere. Every rank gets at
   least one cell. Collective.
*/
static PetscErrorCode BalancedOwnership(PIC pic, PetscInt lx[], PetscInt64 *newmax)
{
  MPI_Comm       comm = PetscObjectComm((PetscObject)pic);
  const PetscInt xs = pic->xs, xm = pic->xm, N = pic->cells;
  PetscMPIInt    size;
  PetscInt       n, *gstart;
  PetscInt64    *cnt, mine, before = 0, total;

  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCall(DMSwarmGetLocalSize(pic->sw, &n));
  PetscCall(PetscMalloc1(xm, &cnt));
  PetscCall(PetscMalloc1(size + 1, &gstart));
  PetscCall(PICParticlesCountPerCell(pic, cnt));
  mine = n;
  PetscCallMPI(MPI_Exscan(&mine, &before, 1, MPIU_INT64, MPI_SUM, comm));
  {
    PetscMPIInt r;
    PetscCallMPI(MPI_Comm_rank(comm, &r));
    if (!r) before = 0; /* MPI_Exscan leaves rank 0's result undefined */
  }
  PetscCall(MPIU_Allreduce(&mine, &total, 1, MPIU_INT64, MPI_SUM, comm));
  /* rank r starts at the cell boundary i where the particles before it, B(i), come closest to
     r/size of all: each rank proposes its best boundary among its own (B is non-decreasing, so
     that is one of the two around the crossing) with the distance, and MPI_MINLOC picks the
     best proposal of all ranks */
  {
    struct {
      double d;
      int    i;
    } * prop, *best;
    PetscInt64 *B;
    PetscInt    j = 0;
    PetscCheck(N < PETSC_MPI_INT_MAX, comm, PETSC_ERR_SUP, "load balancing needs fewer than 2^31 cells");
    PetscCall(PetscMalloc3(size, &prop, size, &best, xm + 1, &B));
    B[0] = before;
    for (PetscInt i = 0; i < xm; i++) B[i + 1] = B[i] + cnt[i];
    for (PetscMPIInt r = 1; r < size; r++) {
      const PetscInt64 t = (PetscInt64)r * total;
      PetscInt         c;
      while (j < xm && B[j + 1] * size <= t) j++;
      c = j;
      if (j < xm && (double)(B[j + 1] * size - t) < (double)(t - B[j] * size)) c = j + 1;
      prop[r].d = PetscAbsReal((PetscReal)(B[c] * size - t));
      prop[r].i = (int)(xs + c);
    }
    prop[0].d = 0;
    prop[0].i = 0;
    PetscCallMPI(MPI_Allreduce(prop, best, size, MPI_DOUBLE_INT, MPI_MINLOC, comm));
    for (PetscMPIInt r = 0; r < size; r++) gstart[r] = best[r].i;
    PetscCall(PetscFree3(prop, best, B));
  }
  gstart[0]    = 0;
  gstart[size] = N;
  /* at least one cell each: pushed right from the left end, then left from the right end */
  for (PetscMPIInt r = 1; r < size; r++) gstart[r] = PetscMax(gstart[r], gstart[r - 1] + 1);
  for (PetscMPIInt r = size - 1; r >= 1; r--) gstart[r] = PetscMin(gstart[r], gstart[r + 1] - 1);
  for (PetscMPIInt r = 0; r < size; r++) lx[r] = gstart[r + 1] - gstart[r];
  {
    /* the particles each rank would hold, to judge the new split against the old one */
    PetscInt64 *load, *gload;
    PetscMPIInt r = 0;
    PetscCall(PetscCalloc2(size, &load, size, &gload));
    for (PetscInt i = 0; i < xm; i++) {
      while (r < size - 1 && xs + i >= gstart[r + 1]) r++;
      load[r] += cnt[i];
    }
    PetscCall(MPIU_Allreduce(load, gload, size, MPIU_INT64, MPI_SUM, comm));
    *newmax = 0;
    for (r = 0; r < size; r++) *newmax = PetscMax(*newmax, gload[r]);
    PetscCall(PetscFree2(load, gload));
  }
  PetscCall(PetscFree(cnt));
  PetscCall(PetscFree(gstart));
  PetscFunctionReturn(0);
}

/* A global vector of the old grid copied into the one of the new grid, entry by entry (in 1D
   the DMDA's global numbering is the natural one whatever the ownership) */
static PetscErrorCode CopyToNewLayout(Vec from, Vec to)
{
  IS         is;
  VecScatter sc;
  PetscInt   lo, hi;

  PetscFunctionBegin;
  PetscCall(VecGetOwnershipRange(to, &lo, &hi));
  PetscCall(ISCreateStride(PetscObjectComm((PetscObject)to), hi - lo, lo, 1, &is));
  PetscCall(VecScatterCreate(from, is, to, is, &sc));
  PetscCall(VecScatterBegin(sc, from, to, INSERT_VALUES, SCATTER_FORWARD));
  PetscCall(VecScatterEnd(sc, from, to, INSERT_VALUES, SCATTER_FORWARD));
  PetscCall(VecScatterDestroy(&sc));
  PetscCall(ISDestroy(&is));
  PetscFunctionReturn(0);
}

/*
   PICRepartition - gives rank r the cells lx[r] (in rank order; every lx[r] >= 1, their sum
   the number of cells): a new grid with that ownership, the cell state, deposit sums and
   minimum energies copied into it exactly, the ghost cells updated, the particles moved to
   their new owners, and the time stepper given the new grid and state. Used by the load
   balancer and by a restart on the same ranks from a balanced run. Collective.
*/
PetscErrorCode PICRepartition(PIC pic, const PetscInt lx[])
{
  MPI_Comm    comm = PetscObjectComm((PetscObject)pic);
  PetscMPIInt size;
  PetscInt    sum  = 0;
  PetscBool   same = PETSC_TRUE;
  Vec         os, oa, oe;

  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  for (PetscMPIInt r = 0; r < size; r++) {
    PetscCheck(lx[r] >= 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "repartition gives rank %d %" PetscInt_FMT " cells: every rank needs at least one", r, lx[r]);
    sum += lx[r];
    if (pic->ranges[r + 1] - pic->ranges[r] != lx[r]) same = PETSC_FALSE;
  }
  PetscCheck(sum == pic->cells, comm, PETSC_ERR_ARG_WRONG, "repartition of %" PetscInt_FMT " cells gives out %" PetscInt_FMT, pic->cells, sum);
  if (same) PetscFunctionReturn(0);
  PetscCall(PetscObjectReference((PetscObject)pic->state));
  PetscCall(PetscObjectReference((PetscObject)pic->acc));
  PetscCall(PetscObjectReference((PetscObject)pic->emin));
  os = pic->state;
  oa = pic->acc;
  oe = pic->emin;
  PetscCall(PICGridDestroy(pic));
  PetscCall(PICGridCreate(pic, lx));
  PetscCall(CopyToNewLayout(os, pic->state));
  PetscCall(CopyToNewLayout(oa, pic->acc));
  PetscCall(CopyToNewLayout(oe, pic->emin));
  PetscCall(VecDestroy(&os));
  PetscCall(VecDestroy(&oa));
  PetscCall(VecDestroy(&oe));
  PetscCall(PICStateGhostUpdate(pic));
  if (pic->sw) PetscCall(PICParticlesMoveToOwners(pic));
  if (pic->setupcalled) {
    PetscCall(TSSetDM(pic->ts, pic->da));
    PetscCall(TSSetSolution(pic->ts, pic->state));
  }
  PetscFunctionReturn(0);
}

/*
   PICBalanceStep - after step number step (counted from 0 at the start of the run): every
   -pic_balance_interval steps, repartition the cells by particle count if the largest local
   particle count exceeds the mean by -pic_balance_threshold. Collective.
*/
PetscErrorCode PICBalanceStep(PIC pic, PetscInt step)
{
  MPI_Comm    comm = PetscObjectComm((PetscObject)pic);
  PetscMPIInt size;
  PetscInt    n, *lx;
  PetscInt64  loc[2], glob[2];

  PetscFunctionBegin;
  if (pic->bal.interval <= 0 || !pic->sw || step % pic->bal.interval) PetscFunctionReturn(0);
  PetscCallMPI(MPI_Comm_size(comm, &size));
  if (size == 1) PetscFunctionReturn(0);
  PetscCall(PetscLogStagePush(PIC_StageBalance));
  PetscCall(PetscLogEventBegin(PIC_Balance, 0, 0, 0, 0));
  PetscCall(DMSwarmGetLocalSize(pic->sw, &n));
  /* the largest local count and the total */
  loc[0] = n;
  loc[1] = n;
  PetscCall(MPIU_Allreduce(&loc[0], &glob[0], 1, MPIU_INT64, MPI_MAX, comm));
  PetscCall(MPIU_Allreduce(&loc[1], &glob[1], 1, MPIU_INT64, MPI_SUM, comm));
  if (glob[1] > 0 && (PetscReal)glob[0] * size > pic->bal.threshold * (PetscReal)glob[1]) {
    const PetscReal mean   = (PetscReal)glob[1] / size;
    PetscInt64      newmax = 0;
    PetscCall(PetscMalloc1(size, &lx));
    PetscCall(BalancedOwnership(pic, lx, &newmax));
    /* a cell's particles go to one rank, so the split cannot be finer than a cell: repartition
       only if that removes at least half of the excess over the mean (no repartition after
       repartition that cannot get below the threshold) */
    if ((PetscReal)newmax <= (PetscReal)glob[0] - 0.5 * ((PetscReal)glob[0] - mean)) {
      PetscCall(PetscInfo(pic, "step %" PetscInt_FMT ": largest rank holds %" PetscInt64_FMT " of %" PetscInt64_FMT " particles (%.3f of the mean): repartitioning the cells (then %.3f)\n", step, glob[0], glob[1], (double)(glob[0] / mean), (double)(newmax / mean)));
      PetscCall(PICRepartition(pic, lx));
      pic->diag.nbalance++;
    } else PetscCall(PetscInfo(pic, "step %" PetscInt_FMT ": largest rank holds %.3f of the mean; a new split by cells would hold %.3f: not worth it\n", step, (double)(glob[0] / mean), (double)(newmax / mean)));
    PetscCall(PetscFree(lx));
  }
  PetscCall(PetscLogEventEnd(PIC_Balance, 0, 0, 0, 0));
  PetscCall(PetscLogStagePop());
  PetscFunctionReturn(0);
}
