/* HDF5 output through PETSc's viewer: one file, written under a temporary name of its own and
   renamed over the file when complete (fileio.c), so that a failed run never leaves a partial
   file under the requested name and never replaces anything but a regular file. */
#include "picimpl.h"
#include <petscviewerhdf5.h>
#include <stdlib.h>

/* Everything the output holds, made before the file is opened: the collective work (vectors of
   the fields, totals, errors) is done while nothing can fail half-way on some ranks only. */
typedef struct {
  Vec       x, cell[4], faces, exact[4];
  PetscReal t, mass, energy, in[2], err[4];
  PetscInt  steps, isize;
  PetscBool has, hasexact;
  char     *opts;
} PICOutputData;

static const char *const PICOutputCellFields[4] = {"rho", "u", "e", "p"};

#define PIC_H5CALL(call, what) PetscCheck((call) >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "HDF5 could not write %s (%s)", path, what)

/*
   The n values of this rank at its place (MPI_Exscan of n) in the new 1D dataset path of the
   open HDF5 viewer, with HDF5 itself on the viewer's file: PETSc's viewer writes Vecs, whose
   values are reals, and an id or a count of particles is an unsigned 64-bit integer (openPMD's
   uint64). One hyperslab per rank, written collectively with MPI-IO as VecView_MPI_HDF5() writes
   a Vec; the groups on the way are made. Collective.
*/
PetscErrorCode PICViewerHDF5WriteSlices(PetscViewer v, const char path[], PICH5Type type, PetscInt n, const void *data)
{
  MPI_Comm    comm = PetscObjectComm((PetscObject)v);
  const hid_t ft = type == PIC_H5_UINT64 ? H5T_STD_U64LE : (type == PIC_H5_INT32 ? H5T_STD_I32LE : H5T_IEEE_F64LE), mt = type == PIC_H5_UINT64 ? H5T_NATIVE_UINT64 : (type == PIC_H5_INT32 ? H5T_NATIVE_INT : H5T_NATIVE_DOUBLE);
  PetscInt64  loc = n, off = 0, tot;
  PetscMPIInt rank;
  hid_t       f, lcpl, fs, ms, d, dxpl;
  hsize_t     dim, start, count = (hsize_t)n;
  double      dummy = 0; /* a buffer for a rank without values */

  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Exscan(&loc, &off, 1, MPIU_INT64, MPI_SUM, comm));
  if (!rank) off = 0; /* MPI_Exscan leaves rank 0's undefined */
  PetscCall(MPIU_Allreduce(&loc, &tot, 1, MPIU_INT64, MPI_SUM, comm));
  dim   = (hsize_t)tot;
  start = (hsize_t)off;
  PetscCall(PetscViewerHDF5GetFileId(v, &f));
  PIC_H5CALL(lcpl = H5Pcreate(H5P_LINK_CREATE), "link property list");
  PIC_H5CALL(H5Pset_create_intermediate_group(lcpl, 1), "link property list");
  PIC_H5CALL(fs = H5Screate_simple(1, &dim, NULL), "dataspace");
  PIC_H5CALL(d = H5Dcreate2(f, path, ft, fs, lcpl, H5P_DEFAULT, H5P_DEFAULT), "dataset");
  PIC_H5CALL(ms = H5Screate_simple(1, &count, NULL), "dataspace");
  if (n) PIC_H5CALL(H5Sselect_hyperslab(fs, H5S_SELECT_SET, &start, NULL, &count, NULL), "selection");
  else {
    PIC_H5CALL(H5Sselect_none(fs), "selection");
    PIC_H5CALL(H5Sselect_none(ms), "selection");
  }
  PIC_H5CALL(dxpl = H5Pcreate(H5P_DATASET_XFER), "transfer property list");
#if defined(H5_HAVE_PARALLEL)
  PIC_H5CALL(H5Pset_dxpl_mpio(dxpl, H5FD_MPIO_COLLECTIVE), "transfer property list"); /* as PETSc's viewer */
#endif
  PIC_H5CALL(H5Dwrite(d, mt, ms, fs, dxpl, n ? data : (const void *)&dummy), "values");
  PIC_H5CALL(H5Pclose(dxpl), "transfer property list");
  PIC_H5CALL(H5Sclose(ms), "dataspace");
  PIC_H5CALL(H5Dclose(d), "dataset");
  PIC_H5CALL(H5Sclose(fs), "dataspace");
  PIC_H5CALL(H5Pclose(lcpl), "link property list");
  PetscFunctionReturn(0);
}

/* the data of the output, and the size of its datasets (bytes) and their number */
static PetscErrorCode PICOutputPrepare(PIC pic, PICOutputData *d, PetscInt64 *bytes, PetscInt *nd)
{
  PetscMPIInt size;

  PetscFunctionBegin;
  PetscCall(PetscMemzero(d, sizeof(*d)));
  PetscCallMPI(MPI_Comm_size(PetscObjectComm((PetscObject)pic), &size));
  d->isize = size;
  PetscCall(PICUpdateCells(pic));
  PetscCall(PICGetTime(pic, &d->t, &d->steps));
  PetscCall(PICComputeTotals(pic, &d->mass, &d->energy));
  PetscCall(PICGetBoundaryTotals(pic, &d->in[0], &d->in[1]));
  {
    /* a failed run stops before the reference's time: no errors then */
    const PetscBool complete = (PetscBool)(strncmp(pic->status, "failed", 6) != 0);
    d->has                   = PETSC_FALSE;
    d->hasexact              = PETSC_FALSE;
    if (complete) PetscCall(PICComputeErrors(pic, &d->has, d->err));
    if (complete) PetscCall(PICExactCellAverages(pic, &d->hasexact, d->exact)); /* /exact: what the errors compare with */
  }
  PetscCall(DMGetCoordinates(pic->da, &d->x));
  PetscCall(PetscObjectReference((PetscObject)d->x));
  PetscCall(PetscObjectSetName((PetscObject)d->x, "x"));
  for (PetscInt q = 0; q < 4; q++) PetscCall(PICGetCellField(pic, PICOutputCellFields[q], &d->cell[q]));
  /* the faces: the owned cells' left faces, and xmax on the last rank */
  PetscCall(PICGridGetFacesVec(pic, &d->faces));
  PetscCall(PetscOptionsGetAll(((PetscObject)pic)->options, &d->opts));
  *nd    = d->hasexact ? 10 : 6;
  *bytes = 8 * ((PetscInt64)(d->hasexact ? 10 : 6) * pic->cells + 1);
  /* the scheme's datasets: the particles, the Lagrangian scheme's zones */
  if (pic->scheme.ops.outputsize) PetscCall((*pic->scheme.ops.outputsize)(pic, bytes, nd));
  PetscCall(PICMaterialsOutputSize(pic, bytes, nd));
  PetscCall(PICHistoryPrepareOutput(pic, bytes, nd)); /* the current state recorded; /history */
  *bytes += (PetscInt64)strlen(d->opts) + 4096;       /* the attributes */
  PetscFunctionReturn(0);
}

static PetscErrorCode PICOutputRelease(PIC pic, PICOutputData *d)
{
  PetscFunctionBegin;
  PetscCall(VecDestroy(&d->x));
  for (PetscInt q = 0; q < 4; q++) PetscCall(VecDestroy(&d->cell[q]));
  for (PetscInt q = 0; q < 4 && d->hasexact; q++) PetscCall(VecDestroy(&d->exact[q]));
  PetscCall(VecDestroy(&d->faces));
  PetscCall(PetscFree(d->opts));
  PetscFunctionReturn(0);
}

/* the writes into the open viewer */
static PetscErrorCode PICOutputWrite(PIC pic, PICOutputData *d, PetscViewer v)
{
  PetscFunctionBegin;
  PetscCall(PetscViewerHDF5PushGroup(v, "/grid"));
  PetscCall(VecView(d->x, v));
  for (PetscInt q = 0; q < 4; q++) PetscCall(VecView(d->cell[q], v));
  PetscCall(VecView(d->faces, v));
  PetscCall(PetscViewerHDF5PopGroup(v));
  if (d->hasexact) {
    /* the exact solution's cell averages, the reference of the l1_* errors */
    PetscCall(PetscViewerHDF5PushGroup(v, "/exact"));
    for (PetscInt q = 0; q < 4; q++) PetscCall(VecView(d->exact[q], v));
    PetscCall(PetscViewerHDF5PopGroup(v));
  }

  if (pic->scheme.ops.viewhdf5) PetscCall((*pic->scheme.ops.viewhdf5)(pic, v));
  PetscCall(PICMaterialsViewHDF5(pic, v));
  PetscCall(PICHistoryViewHDF5(pic, v, "/history"));

  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "scene", PETSC_STRING, pic->scene.name));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "scheme", PETSC_STRING, pic->scheme.name));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "interp", PETSC_STRING, pic->sw ? pic->interp.name : "none")); /* a scheme without particles: none, and ppc 0 */
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "eos", PETSC_STRING, pic->eos.name));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "viscosity", PETSC_STRING, pic->visc.name));
  PetscCall(PICEOSViewHDF5(pic, v)); /* the EOS's own attributes (a stiffened gas: pinf) */
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "time", PETSC_REAL, &d->t));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "steps", PETSC_INT, &d->steps));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "cells", PETSC_INT, &pic->cells));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "grid", PETSC_STRING, PICGridTypes[pic->gridtype]));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "regrids", PETSC_INT, &pic->diag.nregrid));
  {
    const PetscInt ppc = pic->sw ? pic->ppc : 0;
    PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "ppc", PETSC_INT, &ppc));
  }
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "ranks", PETSC_INT, &d->isize));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "gamma", PETSC_REAL, &pic->gamma));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "wall_time", PETSC_REAL, &pic->diag.wall));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "mass_initial", PETSC_REAL, &pic->diag.mass0));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "mass_final", PETSC_REAL, &d->mass));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "energy_initial", PETSC_REAL, &pic->diag.energy0));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "energy_final", PETSC_REAL, &d->energy));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "mass_in", PETSC_REAL, &d->in[0]));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "energy_in", PETSC_REAL, &d->in[1]));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "bc_left", PETSC_STRING, PICBCTypes[pic->bc[0]]));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "bc_right", PETSC_STRING, PICBCTypes[pic->bc[1]]));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "status", PETSC_STRING, pic->status[0] ? pic->status : "complete"));
  if (d->has) {
    PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "reference", PETSC_STRING, pic->reference));
    PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "l1_rho", PETSC_REAL, &d->err[0]));
    PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "l1_u", PETSC_REAL, &d->err[1]));
    PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "l1_p", PETSC_REAL, &d->err[2]));
    PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "l1_e", PETSC_REAL, &d->err[3]));
  }
  /* which run wrote the file */
  {
    const char *version;
    PetscCall(PICGetVersion(&version));
    PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "version", PETSC_STRING, version));
    PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "units", PETSC_STRING, PIC_UNITS_NOTE));
  }
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "run_id", PETSC_STRING, pic->runid));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "options", PETSC_STRING, d->opts));
  PetscCall(PICTestWriteHook(pic, "output"));
  PetscFunctionReturn(0);
}

/* the subject of the messages about the output file: "-pic_output 'FILE'" or "the output 'FILE'" */
static const char *OutputOption(PIC pic, const char file[])
{
  return strcmp(file, pic->output) ? NULL : "-pic_output";
}

/* writes the output into file; the result in f (f->ok) */
static PetscErrorCode PICWriteOutputFile(PIC pic, const char file[], PICFile *f)
{
  PICOutputData  d;
  PetscInt64     bytes = 0;
  PetscInt       nd    = 0;
  PetscErrorCode ierr;

  PetscFunctionBegin;
  PetscCall(PetscLogStagePush(PIC_StageOutput));
  PetscCall(PetscLogEventBegin(PIC_Output, pic, 0, 0, 0));
  PetscCall(PICOutputPrepare(pic, &d, &bytes, &nd));
  PetscCall(PICFileOpen(pic, OutputOption(pic, file), file, bytes, nd, f));
  ierr = PICFileWritable(f) ? PICOutputWrite(pic, &d, f->viewer) : 0;
  PetscCall(PICFileClose(f, ierr));
  PetscCall(PICOutputRelease(pic, &d));
  PetscCall(PetscLogEventEnd(PIC_Output, pic, 0, 0, 0));
  PetscCall(PetscLogStagePop());
  PetscFunctionReturn(0);
}

/* the beginning of the message of a failed output write: cause, file, what was kept */
static PetscErrorCode OutputFailure(PIC pic, const char file[], PICFile *f, char msg[], size_t len)
{
  char      subject[PETSC_MAX_PATH_LEN + 32], head[3 * PETSC_MAX_PATH_LEN];
  PetscBool complete;

  PetscFunctionBegin;
  PetscCall(PetscSNPrintf(subject, sizeof(subject), "%s '%s'", OutputOption(pic, file) ? "-pic_output" : "the output", file));
  PetscCall(PICFileFailure(f, subject, head, sizeof(head), &complete));
  if (complete) PetscCall(PetscStrncpy(msg, head, len));
  else if (f->existed) PetscCall(PetscSNPrintf(msg, len, "%s: the previous %s is unchanged", head, file));
  else PetscCall(PetscSNPrintf(msg, len, "%s: no output was written", head));
  PetscFunctionReturn(0);
}

/*@C
   PICWriteHDF5 - writes the grid fields, the particles and the run's attributes to an HDF5 file

   Collective

   Input Parameters:
+  pic - the object
-  file - the file name; it appears only once complete (written as a temporary FILE.XXXXXX.tmp
          beside it, then renamed; a symbolic link is written through; anything else that is not
          a regular file is refused). If the write fails (e.g. no space left on device, a
          file-size limit), the previous file is left as it was and no temporary remains.

   Layout:
$  /grid/x /grid/rho /grid/u /grid/e /grid/p      cell centres, global cell order
$  /grid/faces                                    the cells+1 face positions
$  /particles/x /particles/m /particles/u /particles/e [/particles/rho]
$  /exact/rho /exact/u /exact/p /exact/e         the exact solution's cell averages (the reference of
$                                                 the l1_* errors), where that is the reference
$  attributes of /: scene scheme interp eos viscosity time steps cells ppc ranks
$                   gamma [pinf] wall_time mass_initial mass_final energy_initial energy_final
$                   run_id (16 hex digits, one per run) options (the options of the run)

   Level: beginner
@*/
PetscErrorCode PICWriteHDF5(PIC pic, const char file[])
{
  PICFile f;
  char    msg[4 * PETSC_MAX_PATH_LEN];

  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  PetscCall(PICWriteOutputFile(pic, file, &f));
  if (!f.ok) {
    PetscCall(OutputFailure(pic, file, &f, msg, sizeof(msg)));
    SETERRQ(PetscObjectComm((PetscObject)pic), PETSC_ERR_FILE_WRITE, "%s", msg);
  }
  PetscFunctionReturn(0);
}

/*
   PICWriteFinalOutput - the final output of a run: writes pic->output as PICWriteHDF5() does.
   If that fails, the state is kept in a checkpoint: -pic_checkpoint_file if checkpoints were
   asked for and it is not where the output failed (the same directory; for a full disk or a
   quota, the same file system), else $TMPDIR/picgas-rescue-RUNID.h5 (TMPDIR unset: /tmp); then
   one error: the cause and the file, what was kept, and where the final state is with the
   command that writes the output from it (or that no checkpoint could be written).
   Nothing if pic->output is empty. Collective.
*/
PetscErrorCode PICWriteFinalOutput(PIC pic)
{
  MPI_Comm    comm = PetscObjectComm((PetscObject)pic);
  PICFile     f, g;
  char        msg[4 * PETSC_MAX_PATH_LEN], cand[2][PETSC_MAX_PATH_LEN], last[3 * PETSC_MAX_PATH_LEN] = "";
  PetscInt    ncand = 0;
  const char *tmpdir;

  PetscFunctionBegin;
  PetscValidHeaderSpecific(pic, PIC_CLASSID, 1);
  if (!pic->output[0]) PetscFunctionReturn(0);
  PetscCall(PICWriteOutputFile(pic, pic->output, &f));
  if (f.ok) PetscFunctionReturn(0);
  PetscCall(OutputFailure(pic, pic->output, &f, msg, sizeof(msg)));
  /* where the state can go */
  if (pic->ck.requested && pic->ck.file[0] && !PICFileSameDirectory(pic->ck.file, f.target, PICFileSpaceRelated(&f))) PetscCall(PetscStrncpy(cand[ncand++], pic->ck.file, sizeof(cand[0])));
  tmpdir = getenv("TMPDIR");
  if (!tmpdir || !tmpdir[0]) tmpdir = "/tmp";
  PetscCall(PetscSNPrintf(cand[ncand++], sizeof(cand[0]), "%s/picgas-rescue-%s.h5", tmpdir, pic->runid));
  for (PetscInt c = 0; c < ncand; c++) {
    PetscCall(PICCheckpointWriteFile(pic, cand[c], c == 0 && pic->ck.requested && !strcmp(cand[c], pic->ck.file) ? "-pic_checkpoint_file" : NULL, &g));
    if (g.ok) SETERRQ(comm, PETSC_ERR_FILE_WRITE, "%s; the final state is in the checkpoint '%s': write the output with picgas -pic_restart %s -pic_output %s", msg, cand[c], cand[c], pic->output);
    {
      char subject[PETSC_MAX_PATH_LEN + 32];
      PetscCall(PetscSNPrintf(subject, sizeof(subject), "'%s'", cand[c]));
      PetscBool complete;
      PetscCall(PICFileFailure(&g, subject, last, sizeof(last), &complete));
    }
  }
  SETERRQ(comm, PETSC_ERR_FILE_WRITE, "%s; no checkpoint of the final state could be written either (%s)", msg, last);
}
