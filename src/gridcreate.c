/* The grid of a PIC object: its DMDAs, vectors, ownership ranges and the per-cell arrays of
   the kernels (created at set-up and for every repartition); grid.c has the faces. */
#include "picimpl.h"

/*
   PICGridCreate - the grid: the cell-state DMDA with ownership lx[] (NULL: PETSc's split and the
   -pic_da_ options, at set-up), its companions of one field, of the accumulators and of the
   minimum particle energy, their vectors, the ownership ranges and the per-cell arrays of the
   kernels. PICSetUp() calls it once, the load balancer for every repartition (after
   PICGridDestroy()). Collective.
*/
PetscErrorCode PICGridCreate(PIC pic, const PetscInt lx[])
{
  MPI_Comm        comm = PetscObjectComm((PetscObject)pic);
  PetscMPIInt     size;
  const PetscInt *own;
  PetscInt        M;
  char            sub[256];

  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCall(PICGetSubPrefix(pic, sub, sizeof(sub)));
  /* stencil width 1, so that a rank may own a single cell; the faces i-3/2 and i+3/2 of the
     quadratic interpolation come through an exchange of the cells' face values */
  PetscCall(DMDACreate1d(comm, pic->bc[0] == PIC_BC_PERIODIC ? DM_BOUNDARY_PERIODIC : DM_BOUNDARY_GHOSTED, pic->cells, PIC_NF, 1, lx, &pic->da));
  PetscCall(DMSetOptionsPrefix(pic->da, sub));
  if (!lx) PetscCall(DMSetFromOptions(pic->da));
  PetscCall(DMSetUp(pic->da));
  PetscCall(DMDAGetInfo(pic->da, NULL, &M, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL));
  PetscCheck(M >= 2 && M >= size, comm, PETSC_ERR_ARG_OUTOFRANGE, "the grid has %" PetscInt_FMT " cells: need at least 2 and at least one per rank (%d ranks)", M, size);
  PetscCheck(!pic->xf || M == pic->cells, comm, PETSC_ERR_PLIB, "the grid changed its cell count from %" PetscInt_FMT " to %" PetscInt_FMT, pic->cells, M);
  pic->cells = M;
  /* the faces, once: a repartition keeps them */
  if (!pic->xf) PetscCall(PICGridBuildFaces(pic));
  PetscCall(DMDASetFieldName(pic->da, PIC_F_M, "M"));
  PetscCall(DMDASetFieldName(pic->da, PIC_F_RHO, "rho"));
  PetscCall(DMDASetFieldName(pic->da, PIC_F_U, "u"));
  PetscCall(DMDASetFieldName(pic->da, PIC_F_E, "e"));
  PetscCall(DMDASetFieldName(pic->da, PIC_F_P, "p"));
  PetscCall(DMDASetFieldName(pic->da, PIC_F_C, "c"));
  PetscCall(DMDASetFieldName(pic->da, PIC_F_W, "w"));
  PetscCall(DMDASetFieldName(pic->da, PIC_F_U1, "u_new"));
  PetscCall(DMDASetFieldName(pic->da, PIC_F_FL, "face_left"));
  PetscCall(DMDASetFieldName(pic->da, PIC_F_FR, "face_right"));
  PetscCall(DMDAGetCorners(pic->da, &pic->xs, NULL, NULL, &pic->xm, NULL, NULL));
  PetscCall(DMDAGetGhostCorners(pic->da, &pic->gxs, NULL, NULL, &pic->gxm, NULL, NULL));
  PetscCheck(pic->gxs == pic->xs - 1 && pic->gxm == pic->xm + 2, PETSC_COMM_SELF, PETSC_ERR_PLIB, "unexpected ghost layout of the DMDA");
  PetscCall(PICGridSetCoordinates(pic)); /* the cell centres */
  PetscCall(DMDAGetOwnershipRanges(pic->da, &own, NULL, NULL));
  PetscCall(PetscMalloc1(size + 1, &pic->ranges));
  pic->ranges[0] = 0;
  for (PetscMPIInt r = 0; r < size; r++) pic->ranges[r + 1] = pic->ranges[r] + own[r];
  PetscCall(DMDACreateCompatibleDMDA(pic->da, 1, &pic->da1));
  PetscCall(DMDACreateCompatibleDMDA(pic->da, PIC_NA, &pic->daacc));
  PetscCall(DMDACreateCompatibleDMDA(pic->da, 1, &pic->damin));
  PetscCall(DMCreateGlobalVector(pic->da, &pic->state));
  PetscCall(PetscObjectSetName((PetscObject)pic->state, "state"));
  PetscCall(DMCreateLocalVector(pic->da, &pic->lstate));
  PetscCall(DMCreateGlobalVector(pic->daacc, &pic->acc));
  PetscCall(DMCreateLocalVector(pic->daacc, &pic->lacc));
  PetscCall(DMCreateGlobalVector(pic->damin, &pic->emin));
  PetscCall(DMCreateLocalVector(pic->damin, &pic->lemin));
  {
    const PetscInt n = pic->gxm;
    PetscCall(PetscCalloc4(n + 1, &pic->kern.coefmem, n, &pic->kern.ufc, n, &pic->kern.cs, n, &pic->kern.cflag));
    pic->kern.coef = pic->kern.coefmem + 1;
  }
  /* room for the face velocities of a registered interpolation kernel */
  pic->kern.nfaces = pic->gxm + 1;
  PetscCall(PetscCalloc1(pic->kern.nfaces, &pic->kern.faces));
  PetscCall(PetscCalloc1(3 * pic->gxm, &pic->kern.cellscratch));
  PetscFunctionReturn(0);
}

/* PICGridDestroy - frees what PICGridCreate() made. Collective. */
PetscErrorCode PICGridDestroy(PIC pic)
{
  PetscFunctionBegin;
  PetscCall(VecDestroy(&pic->state));
  PetscCall(VecDestroy(&pic->lstate));
  PetscCall(VecDestroy(&pic->acc));
  PetscCall(VecDestroy(&pic->lacc));
  PetscCall(VecDestroy(&pic->emin));
  PetscCall(VecDestroy(&pic->lemin));
  PetscCall(DMDestroy(&pic->da));
  PetscCall(DMDestroy(&pic->da1));
  PetscCall(DMDestroy(&pic->daacc));
  PetscCall(DMDestroy(&pic->damin));
  PetscCall(PetscFree(pic->ranges));
  PetscCall(PetscFree4(pic->kern.coefmem, pic->kern.ufc, pic->kern.cs, pic->kern.cflag));
  pic->kern.coef = NULL;
  PetscCall(PetscFree(pic->kern.faces));
  PetscCall(PetscFree(pic->kern.cellscratch));
  PetscFunctionReturn(0);
}
