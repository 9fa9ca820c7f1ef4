/*
   Reliability: checkpoints and restart, signals, failed steps, and the hidden fault injection
   of the tests.

   A checkpoint (-pic_checkpoint_interval N steps, -pic_checkpoint_time T of simulated time, on
   SIGINT/SIGTERM, and with the last good state of a failed step) is one HDF5 file written
   through PETSc's viewer under a temporary name of its own (FILE.XXXXXX.tmp, src/fileio.c) and
   renamed to FILE when complete and on disk, so the previous checkpoint stays until the new one
   is whole (also when the write fails: a full disk, a file-size limit). It holds everything
   that carries from one step to the next, so that a restart on the same ranks continues bit
   for bit:

     the scheme's datasets       its checkpoint operations (the particle method's particles and
                                 deposit sums, src/schemes/pic/checkpoint.c; lagrange's zones)
     /checkpoint/faces           the grid's cells + 1 faces (an adaptive grid's of that step)
     /checkpoint/history/COLUMN  with -pic_history or -pic_history_csv: the history records so far,
                                 one dataset per column, ending with the record of the
                                 checkpoint's step (src/history.c); optional: a checkpoint
                                 without it restarts the history at its step
     attributes of /             format "picgas-checkpoint", format_version, the settings (scene,
                                 scheme, ..., cells, ppc, gamma, cfl, viscosity, domain, ends,
                                 inflow states), the TS state (time, step, next dt, rejections),
                                 the run's counters (initial totals, what entered through each
                                 end with its compensation, inflow column shift, retries,
                                 particle-steps, wall time), the options used (a string) and
                                 run_id (the run that wrote it; not read by a restart)
     checksum                    on every dataset: a 64-bit sum over its values of a hash of
                                 (global index, bit pattern), independent of the rank count

   -pic_restart FILE checks the file on rank 0 before anything else (raw HDF5 there, because
   PETSc's viewer reports a truncated or foreign file as an HDF5 error trace and cannot tell the
   user which of the two it is; its error stack is silenced): an HDF5 file, the format and its
   version, every root attribute, the settings in range, the faces with their checksum. The
   checkpoint's options are then put into the options database under the options given now
   (those win), so "picgas -pic_restart FILE" alone continues the run; settings that define the
   state (scene, scheme, cells, ppc, gamma, domain, ends, inflow states) must agree with the
   checkpoint or the restart stops with an error naming the option.

   Once they do (at set-up, the run's scheme known and the checkpoint's), the scheme checks its
   own datasets on rank 0 (its checkpointcheck operation: sizes, checksums, values in range;
   restart_check.c gives it the pieces), then loads them (its checkpointload operation), also
   on another number of ranks.
*/
#include "checkpoint.h"
#include <petsc/private/tsimpl.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

PetscLogEvent PIC_Checkpoint, PIC_Restart;

/* ---------------------------------------------------------------------------------------- */
/* checksums                                                                                 */

/* sum over values of Mix(bits + golden * (global index + 1)): the same for any split of the
   dataset into slices, and any changed, moved or lost value changes it */
uint64_t ChecksumAdd(uint64_t sum, const double *a, PetscInt n, PetscInt64 offset)
{
  for (PetscInt i = 0; i < n; i++) {
    uint64_t b;
    memcpy(&b, &a[i], sizeof(b));
    sum += Mix64(b + 0x9e3779b97f4a7c15ULL * (uint64_t)(offset + i + 1));
  }
  return sum;
}

uint64_t ChecksumString(const char *s)
{
  uint64_t sum = 0;
  for (size_t i = 0; s[i]; i++) sum += Mix64((uint64_t)(unsigned char)s[i] + 0x9e3779b97f4a7c15ULL * (uint64_t)(i + 1));
  return sum;
}

/* Collective: the checksum of a parallel Vec in its global order */
PetscErrorCode VecChecksum(Vec v, char hex[32])
{
  const PetscReal *a;
  PetscInt         lo, n;
  uint64_t         loc, sum;

  PetscFunctionBegin;
  PetscCall(VecGetOwnershipRange(v, &lo, NULL));
  PetscCall(VecGetLocalSize(v, &n));
  PetscCall(VecGetArrayRead(v, &a));
  loc = ChecksumAdd(0, a, n, lo);
  PetscCall(VecRestoreArrayRead(v, &a));
  PetscCallMPI(MPI_Allreduce(&loc, &sum, 1, MPI_UINT64_T, MPI_SUM, PetscObjectComm((PetscObject)v)));
  PetscCall(PetscSNPrintf(hex, 32, "%016llx", (unsigned long long)sum));
  PetscFunctionReturn(0);
}

/* The checksum of a dataset as written: the sum over its values (VecChecksum(), hex) plus the
   checksum of the dataset's path, so that two datasets swapped with their checksums, or one
   read under another's name, do not match */
PetscErrorCode PICChecksumWithName(const char hex[], const char path[], char named[32])
{
  uint64_t v = (uint64_t)strtoull(hex, NULL, 16) + ChecksumString(path);

  PetscFunctionBegin;
  PetscCall(PetscSNPrintf(named, 32, "%016llx", (unsigned long long)v));
  PetscFunctionReturn(0);
}

/* Writes v as group/name (native: a plain 1D dataset, for swarm Vecs) and its checksum */
PetscErrorCode WriteVec(PetscViewer viewer, Vec v, const char group[], const char name[], PetscBool native)
{
  char hex[32], path[PETSC_MAX_PATH_LEN], named[32];

  PetscFunctionBegin;
  PetscCall(PetscObjectSetName((PetscObject)v, name));
  PetscCall(PetscViewerHDF5PushGroup(viewer, group));
  if (native) PetscCall(VecViewNative(v, viewer));
  else PetscCall(VecView(v, viewer));
  PetscCall(PetscViewerHDF5PopGroup(viewer));
  PetscCall(VecChecksum(v, hex));
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/%s", group, name));
  PetscCall(PICChecksumWithName(hex, path, named));
  PetscCall(PetscViewerHDF5WriteAttribute(viewer, path, "checksum", PETSC_STRING, named));
  PetscFunctionReturn(0);
}

PetscErrorCode LoadVec(PetscViewer viewer, Vec v, const char group[], const char name[])
{
  PetscFunctionBegin;
  PetscCall(PetscObjectSetName((PetscObject)v, name));
  PetscCall(PetscViewerHDF5PushGroup(viewer, group));
  PetscCall(VecLoad(v, viewer));
  PetscCall(PetscViewerHDF5PopGroup(viewer));
  PetscFunctionReturn(0);
}

/* ---------------------------------------------------------------------------------------- */
/* the attributes of a checkpoint                                                            */

/* The list of the root attributes: every one is written, read back and checked, and covered by
   attributes_checksum. The schemes' attributes are in it too (particle_scheme,
   individual_density, particles, written by the particle method's checkpointprepare;
   lagrange_xl, lagrange_vl by lagrange's; 0 in the others' checkpoints), so that a checkpoint
   has the same attributes whatever wrote it and the core reads them without asking which
   scheme wrote it. Room: 40 reals, 16 integers, 8 longs, 8 strings (PICCheckpointAttributes). */
void PICCheckpointAttributesOf(PICCheckpointHeader *h, PICCheckpointAttributes *a)
{
#define RA(s, p) (a->real[a->nreal].name = (s), a->real[a->nreal++].v = (p))
#define IA(s, p) (a->ints[a->nint].name = (s), a->ints[a->nint++].v = (p))
#define LA(s, p) (a->longs[a->nlong].name = (s), a->longs[a->nlong++].v = (p))
#define SA(s, p) (a->strs[a->nstr].name = (s), a->strs[a->nstr].v = (p), a->strs[a->nstr++].len = sizeof(p))
  a->nreal = a->nint = a->nlong = a->nstr = 0;
  RA("gamma", &h->gamma);
  RA("cfl", &h->cfl);
  RA("visc_linear", &h->nu);
  RA("visc_quadratic", &h->mu);
  RA("xmin", &h->xmin);
  RA("xmax", &h->xmax);
  RA("inflow_left_rho", &h->inflow[0][0]);
  RA("inflow_left_u", &h->inflow[0][1]);
  RA("inflow_left_p", &h->inflow[0][2]);
  RA("inflow_right_rho", &h->inflow[1][0]);
  RA("inflow_right_u", &h->inflow[1][1]);
  RA("inflow_right_p", &h->inflow[1][2]);
  RA("time", &h->time);
  RA("dt", &h->dt);
  RA("max_time", &h->tmax);
  RA("mass_initial", &h->mass0);
  RA("energy_initial", &h->energy0);
  RA("mass_in_left", &h->inm[0][0]);
  RA("mass_in_left_c", &h->inm[0][1]);
  RA("mass_in_right", &h->inm[1][0]);
  RA("mass_in_right_c", &h->inm[1][1]);
  RA("energy_in_left", &h->ine[0][0]);
  RA("energy_in_left_c", &h->ine[0][1]);
  RA("energy_in_right", &h->ine[1][0]);
  RA("energy_in_right_c", &h->ine[1][1]);
  RA("inflow_shift_left", &h->inshift[0]);
  RA("inflow_shift_right", &h->inshift[1]);
  RA("wall_time", &h->wall);
  RA("lagrange_xl", &h->lagxl);
  RA("lagrange_vl", &h->lagvl);
  RA("eos_pinf", &h->pinf);
  IA("format_version", &h->version);
  IA("cells", &h->cells);
  IA("ppc", &h->ppc);
  IA("ranks", &h->ranks);
  IA("step", &h->step);
  IA("ts_reject", &h->reject);
  IA("retries", &h->retries);
  IA("particle_scheme", &h->particles_scheme);
  IA("individual_density", &h->individual);
  IA("grid_type", &h->gridtype);
  IA("regrids", &h->regrids);
  LA("particles", &h->particles);
  LA("particle_steps", &h->psteps);
  LA("floors", &h->floors);
  LA("splits", &h->splits);
  LA("merges", &h->merges);
  SA("scene", h->scene);
  SA("scheme", h->scheme);
  SA("interp", h->interp);
  SA("move_velocity", h->move);
  SA("bc_left", h->bcl);
  SA("bc_right", h->bcr);
  SA("eos", h->eos);
  if (h->version >= 4) {
    /* the individual scheme's rules: the deposit sums of the checkpoint are the pressure rule's
       (and the minimum per cell the energy exchange's), so a restart must keep them */
    SA("density_update", h->dupd);
    SA("pressure_average", h->pavg);
    SA("energy_exchange", h->exch);
  }
#undef RA
#undef IA
#undef LA
#undef SA
}

uint64_t PICHeaderChecksum(PICCheckpointHeader *h)
{
  PICCheckpointAttributes a;
  uint64_t                sum = 0, b;

  PICCheckpointAttributesOf(h, &a);
  for (PetscInt i = 0; i < a.nreal; i++) {
    double d = (double)*a.real[i].v;
    memcpy(&b, &d, sizeof(b));
    sum += Mix64(ChecksumString(a.real[i].name) ^ Mix64(b));
  }
  for (PetscInt i = 0; i < a.nint; i++) sum += Mix64(ChecksumString(a.ints[i].name) ^ Mix64((uint64_t)(int64_t)*a.ints[i].v + 1));
  for (PetscInt i = 0; i < a.nlong; i++) sum += Mix64(ChecksumString(a.longs[i].name) ^ Mix64((uint64_t)(int64_t)*a.longs[i].v + 2));
  for (PetscInt i = 0; i < a.nstr; i++) sum += Mix64(ChecksumString(a.strs[i].name) ^ Mix64(ChecksumString(a.strs[i].v) + 3));
  return sum;
}

/* ---------------------------------------------------------------------------------------- */
/* writing                                                                                   */

/* wall time of the whole run so far (this process and the runs before a restart) */
static PetscLogDouble RunWallTime(PIC pic)
{
  PetscLogDouble now = 0;
  if (pic->diag.wall0 > 0) (void)PetscTime(&now);
  return pic->diag.wall + (pic->diag.wall0 > 0 ? now - pic->diag.wall0 : 0);
}

/* the datasets of a checkpoint, made before its file is opened (with their checksums); the
   scheme's are its own (its checkpointprepare operation) */
typedef struct {
  Vec   faces;
  char  hfaces[32];
  char *opts;
} PICCheckpointData;

/* the header of the checkpoint of the current state (collective) */
static PetscErrorCode CheckpointHeader(PIC pic, PICCheckpointHeader *h)
{
  MPI_Comm    comm = PetscObjectComm((PetscObject)pic);
  PetscMPIInt size;

  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCall(PetscMemzero(h, sizeof(*h)));
  PetscCall(PetscStrncpy(h->scene, pic->scene.name, sizeof(h->scene)));
  PetscCall(PetscStrncpy(h->scheme, pic->scheme.name, sizeof(h->scheme)));
  PetscCall(PetscStrncpy(h->interp, pic->interp.name, sizeof(h->interp)));
  PetscCall(PetscStrncpy(h->move, PICMoveVelocities[pic->move], sizeof(h->move)));
  PetscCall(PetscStrncpy(h->bcl, PICBCTypes[pic->bc[0]], sizeof(h->bcl)));
  PetscCall(PetscStrncpy(h->bcr, PICBCTypes[pic->bc[1]], sizeof(h->bcr)));
  PetscCall(PetscStrncpy(h->eos, pic->eos.name, sizeof(h->eos)));
  PetscCall(PetscStrncpy(h->dupd, pic->dupd.name, sizeof(h->dupd)));
  PetscCall(PetscStrncpy(h->pavg, PICPressureAverages[pic->pavg], sizeof(h->pavg)));
  PetscCall(PetscStrncpy(h->exch, PICEnergyExchanges[pic->exch], sizeof(h->exch)));
  PetscCheck(pic->scheme.ops.checkpointprepare, comm, PETSC_ERR_SUP, "checkpoints of -pic_scheme %s are not available: the scheme writes none (it has no checkpointprepare operation)", pic->scheme.name);
  h->version  = PIC_CHECKPOINT_VERSION;
  h->pinf     = pic->eos.pinf;
  h->cells    = pic->cells;
  h->ppc      = pic->ppc;
  h->gridtype = pic->gridtype;
  h->regrids  = pic->diag.nregrid;
  h->splits   = (long)pic->diag.nsplit;
  h->merges   = (long)pic->diag.nmerge;
  h->ranks    = size;
  PetscCall(TSGetStepNumber(pic->ts, &h->step));
  PetscCall(TSGetTime(pic->ts, &h->time));
  PetscCall(TSGetTimeStep(pic->ts, &h->dt));
  PetscCall(TSGetMaxTime(pic->ts, &h->tmax));
  h->reject  = pic->ts->reject;
  h->retries = pic->diag.nretry;
  h->gamma   = pic->gamma;
  h->cfl     = pic->cfl;
  h->nu      = pic->nu;
  h->mu      = pic->mu;
  h->xmin    = pic->xmin;
  h->xmax    = pic->xmax;
  PetscCall(PetscArraycpy(&h->inflow[0][0], &pic->inflow[0][0], 6));
  h->mass0   = pic->diag.mass0;
  h->energy0 = pic->diag.energy0;
  h->wall    = RunWallTime(pic);
  {
    /* the open ends' counters live on the ranks of the ends: rank 0 (left), size-1 (right) */
    PetscReal e[2][5];
    for (PetscInt s = 0; s < 2; s++) {
      e[s][0] = pic->ends.inmass[s];
      e[s][1] = pic->ends.inmassc[s];
      e[s][2] = pic->ends.inenergy[s];
      e[s][3] = pic->ends.inenergyc[s];
      e[s][4] = pic->ends.inshift[s];
    }
    PetscCallMPI(MPI_Bcast(e[0], 5, MPIU_REAL, 0, comm));
    PetscCallMPI(MPI_Bcast(e[1], 5, MPIU_REAL, size - 1, comm));
    for (PetscInt s = 0; s < 2; s++) {
      h->inm[s][0]  = e[s][0];
      h->inm[s][1]  = e[s][1];
      h->ine[s][0]  = e[s][2];
      h->ine[s][1]  = e[s][3];
      h->inshift[s] = e[s][4];
    }
  }
  {
    long loc[2] = {(long)pic->diag.particlesteps, (long)pic->diag.nfloor}, glob[2];
    PetscCallMPI(MPI_Allreduce(loc, glob, 2, MPI_LONG, MPI_SUM, comm));
    h->psteps = glob[0];
    h->floors = glob[1];
  }
  PetscFunctionReturn(0);
}

/* the vectors and checksums of the datasets (collective), the size of the datasets (bytes)
   and their number */
static PetscErrorCode CheckpointPrepare(PIC pic, PICCheckpointHeader *h, PICCheckpointData *d, PetscInt64 *bytes, PetscInt *nd)
{
  PetscFunctionBegin;
  PetscCall(PetscMemzero(d, sizeof(*d)));
  PetscCall(PICGridGetFacesVec(pic, &d->faces));
  PetscCall(VecChecksum(d->faces, d->hfaces));
  *nd    = 1;
  *bytes = 8 * ((PetscInt64)pic->cells + 1);
  /* first: the history's record of this step, if due, is the one its monitor would make */
  PetscCall(PICHistoryCheckpointPrepare(pic, bytes, nd));
  PetscCall((*pic->scheme.ops.checkpointprepare)(pic, h, bytes, nd));
  PetscCall(PetscOptionsGetAll(((PetscObject)pic)->options, &d->opts));
  *bytes += (PetscInt64)strlen(d->opts) + 8192; /* the attributes */
  PetscFunctionReturn(0);
}

static PetscErrorCode CheckpointRelease(PIC pic, PICCheckpointData *d)
{
  PetscFunctionBegin;
  PetscCall(VecDestroy(&d->faces));
  if (pic->scheme.ops.checkpointrelease) PetscCall((*pic->scheme.ops.checkpointrelease)(pic));
  PetscCall(PetscFree(d->opts));
  PetscFunctionReturn(0);
}

/* v as group/name (native: a plain 1D dataset, for swarm Vecs) with its checksum hex */
PetscErrorCode ViewWithChecksum(PetscViewer viewer, Vec v, const char group[], const char name[], PetscBool native, const char hex[])
{
  char path[PETSC_MAX_PATH_LEN], named[32];

  PetscFunctionBegin;
  PetscCall(PetscObjectSetName((PetscObject)v, name));
  PetscCall(PetscViewerHDF5PushGroup(viewer, group));
  if (native) PetscCall(VecViewNative(v, viewer));
  else PetscCall(VecView(v, viewer));
  PetscCall(PetscViewerHDF5PopGroup(viewer));
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/%s", group, name));
  PetscCall(PICChecksumWithName(hex, path, named));
  PetscCall(PetscViewerHDF5WriteAttribute(viewer, path, "checksum", PETSC_STRING, named));
  PetscFunctionReturn(0);
}

/* the writes into the open viewer */
static PetscErrorCode CheckpointWriteData(PIC pic, PICCheckpointHeader *h, PICCheckpointData *d, PetscViewer v)
{
  PetscMPIInt             rank;
  char                    hex[32];
  PICCheckpointAttributes a;

  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(PetscObjectComm((PetscObject)pic), &rank));
  PetscCall(ViewWithChecksum(v, d->faces, "/checkpoint", "faces", PETSC_FALSE, d->hfaces));
  PetscCall((*pic->scheme.ops.checkpointwrite)(pic, v));
  PetscCall(PICHistoryCheckpointWrite(pic, v)); /* /checkpoint/history, with the history options */
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "format", PETSC_STRING, PIC_CHECKPOINT_FORMAT));
  PICCheckpointAttributesOf(h, &a);
  for (PetscInt i = 0; i < a.nstr; i++) PetscCall(PetscViewerHDF5WriteAttribute(v, "/", a.strs[i].name, PETSC_STRING, a.strs[i].v));
  for (PetscInt i = 0; i < a.nint; i++) PetscCall(PetscViewerHDF5WriteAttribute(v, "/", a.ints[i].name, PETSC_INT, a.ints[i].v));
  for (PetscInt i = 0; i < a.nlong; i++) PetscCall(PetscViewerHDF5WriteAttribute(v, "/", a.longs[i].name, PETSC_LONG, a.longs[i].v));
  for (PetscInt i = 0; i < a.nreal; i++) PetscCall(PetscViewerHDF5WriteAttribute(v, "/", a.real[i].name, PETSC_REAL, a.real[i].v));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "options", PETSC_STRING, d->opts));
  PetscCall(PetscSNPrintf(hex, sizeof(hex), "%016llx", (unsigned long long)ChecksumString(d->opts)));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "options_checksum", PETSC_STRING, hex));
  PetscCall(PetscSNPrintf(hex, sizeof(hex), "%016llx", (unsigned long long)PICHeaderChecksum(h)));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "attributes_checksum", PETSC_STRING, hex));
  /* which run wrote the file (not read by a restart) */
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "run_id", PETSC_STRING, pic->runid));
  pic->ck.count++;
  /* hidden test hook: die in the middle of the write of checkpoint number K, leaving a partial
     temporary FILE.XXXXXX.tmp next to the previous complete checkpoint */
  if (pic->test.fault.killck > 0 && pic->ck.count == pic->test.fault.killck && !rank) (void)raise(SIGKILL);
  PetscCall(PICTestWriteHook(pic, "checkpoint"));
  PetscFunctionReturn(0);
}

/*
   PICCheckpointWriteFile - writes the complete state to file (a temporary beside it, renamed over
   it when complete and on disk; fileio.c), named by option opt (NULL: none); the result in f
   (f->ok false: the previous file is unchanged, f->why says why). Collective.
*/
PetscErrorCode PICCheckpointWriteFile(PIC pic, const char file[], const char opt[], PICFile *f)
{
  PICCheckpointHeader h;
  PICCheckpointData   d;
  PetscInt64          bytes = 0;
  PetscInt            nd    = 0;
  PetscErrorCode      ierr;

  PetscFunctionBegin;
  PetscCall(PetscLogEventBegin(PIC_Checkpoint, pic, 0, 0, 0));
  PetscCall(CheckpointHeader(pic, &h));
  PetscCall(CheckpointPrepare(pic, &h, &d, &bytes, &nd));
  PetscCall(PICFileOpen(pic, opt, file, bytes, nd, f));
  ierr = PICFileWritable(f) ? CheckpointWriteData(pic, &h, &d, f->viewer) : 0;
  PetscCall(PICFileClose(f, ierr));
  PetscCall(CheckpointRelease(pic, &d));
  if (f->ok) PetscCall(PetscInfo(pic, "checkpoint of step %" PetscInt_FMT " (t = %g) written to %s\n", h.step, (double)h.time, file));
  PetscCall(PetscLogEventEnd(PIC_Checkpoint, pic, 0, 0, 0));
  PetscFunctionReturn(0);
}

/*
   PICCheckpointWrite - writes the complete state to file (a temporary beside it, renamed over it
   when complete). If the write fails the previous checkpoint stays as it was, and the error says
   why, which checkpoint is left and how to continue. Collective.
*/
PetscErrorCode PICCheckpointWrite(PIC pic, const char file[])
{
  MPI_Comm  comm = PetscObjectComm((PetscObject)pic);
  PICFile   f;
  PetscInt  step, prev;
  PetscBool has, complete;
  char      subject[PETSC_MAX_PATH_LEN + 64], head[3 * PETSC_MAX_PATH_LEN], advice[64];

  PetscFunctionBegin;
  PetscCall(PICCheckpointWriteFile(pic, file, strcmp(file, pic->ck.file) ? NULL : "-pic_checkpoint_file", &f));
  if (f.ok) PetscFunctionReturn(0);
  PetscCall(TSGetStepNumber(pic->ts, &step));
  PetscCall(PetscSNPrintf(subject, sizeof(subject), "the checkpoint '%s' at step %" PetscInt_FMT, file, step));
  PetscCall(PICFileFailure(&f, subject, head, sizeof(head), &complete));
  PetscCheck(!complete, comm, PETSC_ERR_FILE_WRITE, "%s", head);
  if (!f.existed) SETERRQ(comm, PETSC_ERR_FILE_WRITE, "%s: no checkpoint was written before", head);
  PetscCall(PICFileReadIntAttribute(comm, f.target, "step", &prev, &has));
  if (PICFileSpaceRelated(&f)) PetscCall(PetscStrncpy(advice, "free space and continue", sizeof(advice)));
  else if (strstr(f.why, "file-size limit")) PetscCall(PetscStrncpy(advice, "raise the file-size limit and continue", sizeof(advice)));
  else PetscCall(PetscStrncpy(advice, "continue", sizeof(advice)));
  if (has) SETERRQ(comm, PETSC_ERR_FILE_WRITE, "%s: the previous checkpoint (step %" PetscInt_FMT ") is unchanged; %s with -pic_restart %s", head, prev, advice, file);
  SETERRQ(comm, PETSC_ERR_FILE_WRITE, "%s: the previous file '%s' is unchanged", head, file);
}

/* ---------------------------------------------------------------------------------------- */
/* options                                                                                   */

/* At set-up: the checkpoint file can be written (a temporary is created and removed beside
   it) and is a regular file if it exists (symbolic links followed). That it is not the output
   file (nor another file the run writes) is PICFileSetUp()'s check of all of them. Collective. */
PetscErrorCode PICCheckpointCheckWritable(PIC pic)
{
  PetscFunctionBegin;
  if (!pic->ck.requested) PetscFunctionReturn(0);
  PetscCall(PICFileCheckWritable(pic, "-pic_checkpoint_file", pic->ck.file, NULL, 0));
  PetscFunctionReturn(0);
}
