/* HDF5 output through PETSc's viewer: one file, written under a temporary name and renamed
   when complete, so that a failed run never leaves a partial file under the requested name. */
#include "picimpl.h"
#include <petscviewerhdf5.h>
#include <errno.h>

static PetscErrorCode WriteCellField(PIC pic, PetscViewer v, const char field[])
{
  Vec f;

  PetscFunctionBegin;
  PetscCall(PICGetCellField(pic, field, &f));
  PetscCall(VecView(f, v));
  PetscCall(VecDestroy(&f));
  PetscFunctionReturn(0);
}

static PetscErrorCode WriteParticleField(PIC pic, PetscViewer v, const char field[], const char name[])
{
  Vec f;

  PetscFunctionBegin;
  PetscCall(DMSwarmCreateGlobalVectorFromField(pic->sw, field, &f));
  PetscCall(PetscObjectSetName((PetscObject)f, name));
  /* a swarm Vec viewed plainly asks for a time step; the native viewer writes a 1D dataset */
  PetscCall(VecViewNative(f, v));
  PetscCall(DMSwarmDestroyGlobalVectorFromField(pic->sw, field, &f));
  PetscFunctionReturn(0);
}

/*@C
   PICWriteHDF5 - writes the grid fields, the particles and the run's attributes to an HDF5 file

   Collective

   Input Parameters:
+  pic - the object
-  file - the file name; it appears only once complete (written as file.tmp, then renamed)

   Layout:
$  /grid/x /grid/rho /grid/u /grid/e /grid/p      cell centres, global cell order
$  /grid/faces                                    the cells+1 face positions
$  /particles/x /particles/m /particles/u /particles/e [/particles/rho]
$  attributes of /: scene scheme interp eos viscosity time steps cells ppc ranks
$                   gamma [pinf] wall_time mass_initial mass_final energy_initial energy_final

   Level: beginner
@*/
PetscErrorCode PICWriteHDF5(PIC pic, const char file[])
{
  PetscViewer v;
  char        tmp[PETSC_MAX_PATH_LEN + 32];
  MPI_Comm    comm;
  PetscMPIInt rank, size;
  PetscReal   t, mass, energy;
  PetscInt    steps, isize;
  Vec         x;
  int         err = 0;

  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  comm = PetscObjectComm((PetscObject)pic);
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCall(PetscLogStagePush(PIC_StageOutput));
  PetscCall(PetscLogEventBegin(PIC_Output, pic, 0, 0, 0));
  PetscCall(PICUpdateCells(pic));
  PetscCall(PICGetTime(pic, &t, &steps));
  PetscCall(PICComputeTotals(pic, &mass, &energy));
  PetscCall(PetscSNPrintf(tmp, sizeof(tmp), "%s.tmp", file));
  PetscCall(PetscViewerHDF5Open(comm, tmp, FILE_MODE_WRITE, &v));

  PetscCall(PetscViewerHDF5PushGroup(v, "/grid"));
  PetscCall(DMGetCoordinates(pic->da, &x));
  PetscCall(PetscObjectSetName((PetscObject)x, "x"));
  PetscCall(VecView(x, v));
  PetscCall(WriteCellField(pic, v, "rho"));
  PetscCall(WriteCellField(pic, v, "u"));
  PetscCall(WriteCellField(pic, v, "e"));
  PetscCall(WriteCellField(pic, v, "p"));
  {
    /* the faces: the owned cells' left faces, and xmax on the last rank */
    Vec F;
    PetscCall(PICGridGetFacesVec(pic, &F));
    PetscCall(VecView(F, v));
    PetscCall(VecDestroy(&F));
  }
  PetscCall(PetscViewerHDF5PopGroup(v));

  if (pic->sw) {
    PetscCall(PetscViewerHDF5PushGroup(v, "/particles"));
    PetscCall(WriteParticleField(pic, v, DMSwarmPICField_coor, "x"));
    PetscCall(WriteParticleField(pic, v, "m", "m"));
    PetscCall(WriteParticleField(pic, v, "u", "u"));
    PetscCall(WriteParticleField(pic, v, "e", "e"));
    if (pic->scheme.ops.individual) PetscCall(WriteParticleField(pic, v, "rho", "rho"));
    PetscCall(PetscViewerHDF5PopGroup(v));
  }
  if (pic->scheme.ops.viewhdf5) PetscCall((*pic->scheme.ops.viewhdf5)(pic, v));

  isize = size;
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "scene", PETSC_STRING, pic->scene.name));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "scheme", PETSC_STRING, pic->scheme.name));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "interp", PETSC_STRING, pic->interp.name));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "eos", PETSC_STRING, pic->eos.name));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "viscosity", PETSC_STRING, pic->visc.name));
  if (pic->eos.stiffened) PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "pinf", PETSC_REAL, &pic->eos.pinf));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "time", PETSC_REAL, &t));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "steps", PETSC_INT, &steps));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "cells", PETSC_INT, &pic->cells));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "grid", PETSC_STRING, PICGridTypes[pic->gridtype]));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "regrids", PETSC_INT, &pic->nregrid));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "ppc", PETSC_INT, &pic->ppc));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "ranks", PETSC_INT, &isize));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "gamma", PETSC_REAL, &pic->gamma));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "wall_time", PETSC_REAL, &pic->wall));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "mass_initial", PETSC_REAL, &pic->mass0));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "mass_final", PETSC_REAL, &mass));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "energy_initial", PETSC_REAL, &pic->energy0));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "energy_final", PETSC_REAL, &energy));
  {
    PetscReal in[2];
    PetscCall(PICGetBoundaryTotals(pic, &in[0], &in[1]));
    PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "mass_in", PETSC_REAL, &in[0]));
    PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "energy_in", PETSC_REAL, &in[1]));
    PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "bc_left", PETSC_STRING, PICBCTypes[pic->bc[0]]));
    PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "bc_right", PETSC_STRING, PICBCTypes[pic->bc[1]]));
  }
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "status", PETSC_STRING, pic->status[0] ? pic->status : "complete"));
  {
    PetscBool has;
    PetscReal err[4];
    /* a failed run stops before the reference's time: no errors then */
    const PetscBool complete = (PetscBool)(strncmp(pic->status, "failed", 6) != 0);
    has      = PETSC_FALSE;
    if (complete) PetscCall(PICComputeErrors(pic, &has, err));
    if (has) {
      PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "reference", PETSC_STRING, pic->reference));
      PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "l1_rho", PETSC_REAL, &err[0]));
      PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "l1_u", PETSC_REAL, &err[1]));
      PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "l1_p", PETSC_REAL, &err[2]));
      PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "l1_e", PETSC_REAL, &err[3]));
    }
  }
  PetscCall(PetscViewerDestroy(&v));

  if (!rank && rename(tmp, file)) err = errno ? errno : 1;
  PetscCallMPI(MPI_Bcast(&err, 1, MPI_INT, 0, comm));
  PetscCheck(!err, comm, PETSC_ERR_FILE_WRITE, "cannot rename '%s' to '%s': %s", tmp, file, strerror(err));
  PetscCall(PetscLogEventEnd(PIC_Output, pic, 0, 0, 0));
  PetscCall(PetscLogStagePop());
  PetscFunctionReturn(0);
}
