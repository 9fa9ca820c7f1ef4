/* The order of the particles: the sort by cell (and by position inside a cell), and the counts
   per cell that use it */
#include "../../picimpl.h"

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
  const PetscInt xs = pic->xs, xm = pic->xm;
  PetscInt       n, *perm, *start, *rank;
  PetscReal     *tmp, *key, *fld[5];
  PetscInt64    *pid;
  PICFields      f;
  PetscMPIInt    r;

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
  pic->diag.nsort++;
  PetscCall(PetscLogEventEnd(PIC_Sort, 0, 0, 0, 0));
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

/* Particles per owned cell (see picimpl.h), counted in runs of one cell: the particles are
   sorted by cell, mostly, and an increment of the same counter in memory per particle would be
   a chain of dependent stores and loads. Not collective. */
PetscErrorCode PICParticlesCountPerCell(PIC pic, PetscInt64 cnt[])
{
  const PetscInt xs = pic->xs, xm = pic->xm;
  PetscInt       n, cc            = -1;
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
