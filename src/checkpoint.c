/*
   Reliability: checkpoints and restart, signals, failed steps, and the hidden fault injection
   of the tests.

   A checkpoint (-pic_checkpoint_interval N steps, -pic_checkpoint_time T of simulated time, on
   SIGINT/SIGTERM, and with the last good state of a failed step) is one HDF5 file written
   through PETSc's viewer as FILE.tmp and renamed to FILE when complete, so the previous
   checkpoint stays until the new one is whole. It holds everything that carries from one step
   to the next, so that a restart on the same ranks continues bit for bit:

     /particles/x m u e [rho]    every particle field, rank by rank in each rank's own order
     /checkpoint/particle_counts particles per rank, /checkpoint/cell_starts first cell per rank
     /checkpoint/acc, emin       the deposit sums and the minimum particle energy per cell (the
                                 cell state is recomputed from them exactly as after a step)
     /checkpoint/zones           -pic_scheme lagrange: the zones (instead of the above)
     /checkpoint/faces           the grid's cells + 1 faces (an adaptive grid's of that step)
     attributes of /             format "picgas-checkpoint", format_version, the settings (scene,
                                 scheme, ..., cells, ppc, gamma, cfl, viscosity, domain, ends,
                                 inflow states), the TS state (time, step, next dt, rejections),
                                 the run's counters (initial totals, what entered through each
                                 end with its compensation, inflow column shift, retries,
                                 particle-steps, wall time) and the options used (a string)
     checksum                    on every dataset: a 64-bit sum over its values of a hash of
                                 (global index, bit pattern), independent of the rank count

   -pic_restart FILE checks the file on rank 0 before anything else (raw HDF5 there, because
   PETSc's viewer reports a truncated or foreign file as an HDF5 error trace and cannot tell the
   user which of the two it is; its error stack is silenced): an HDF5 file, the format and its
   version, every attribute and dataset with its size, the checksums, and particle values in
   range. The checkpoint's options are then put into the options database under the options
   given now (those win), so "picgas -pic_restart FILE" alone continues the run; settings that
   define the state (scene, scheme, cells, ppc, gamma, domain, ends, inflow states) must agree
   with the checkpoint or the restart stops with an error naming the option.

   On a different number of ranks (or another decomposition) the particles are read in even
   slices, sent to the owner of their cell (PICParticlesMoveToOwners(), MPI_Alltoallv) and sorted by
   position on each rank; the deposit sums are global vectors, so the state is again exactly
   the checkpoint's and the run continues to round-off.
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

/* Writes v as group/name (native: a plain 1D dataset, for swarm Vecs) and its checksum */
PetscErrorCode WriteVec(PetscViewer viewer, Vec v, const char group[], const char name[], PetscBool native)
{
  char hex[32], path[PETSC_MAX_PATH_LEN];

  PetscFunctionBegin;
  PetscCall(PetscObjectSetName((PetscObject)v, name));
  PetscCall(PetscViewerHDF5PushGroup(viewer, group));
  if (native) PetscCall(VecViewNative(v, viewer));
  else PetscCall(VecView(v, viewer));
  PetscCall(PetscViewerHDF5PopGroup(viewer));
  PetscCall(VecChecksum(v, hex));
  PetscCall(PetscSNPrintf(path, sizeof(path), "%s/%s", group, name));
  PetscCall(PetscViewerHDF5WriteAttribute(viewer, path, "checksum", PETSC_STRING, hex));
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

PetscInt RealAttrs(PICCheckpointHeader *h, RealAttr a[])
{
  PetscInt n = 0;
#define RA(s, p) (a[n].name = (s), a[n].v = (p), n++)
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
#undef RA
  return n;
}


PetscInt IntAttrs(PICCheckpointHeader *h, IntAttr a[])
{
  PetscInt n = 0;
  a[n].name = "format_version", a[n++].v = &h->version;
  a[n].name = "cells", a[n++].v = &h->cells;
  a[n].name = "ppc", a[n++].v = &h->ppc;
  a[n].name = "ranks", a[n++].v = &h->ranks;
  a[n].name = "step", a[n++].v = &h->step;
  a[n].name = "ts_reject", a[n++].v = &h->reject;
  a[n].name = "retries", a[n++].v = &h->retries;
  a[n].name = "particle_scheme", a[n++].v = &h->particles_scheme;
  a[n].name = "individual_density", a[n++].v = &h->individual;
  a[n].name = "grid_type", a[n++].v = &h->gridtype;
  a[n].name = "regrids", a[n++].v = &h->regrids;
  return n;
}


PetscInt LongAttrs(PICCheckpointHeader *h, LongAttr a[])
{
  PetscInt n = 0;
  a[n].name = "particles", a[n++].v = &h->particles;
  a[n].name = "particle_steps", a[n++].v = &h->psteps;
  a[n].name = "floors", a[n++].v = &h->floors;
  a[n].name = "splits", a[n++].v = &h->splits;
  a[n].name = "merges", a[n++].v = &h->merges;
  return n;
}


PetscInt StrAttrs(PICCheckpointHeader *h, StrAttr a[])
{
  PetscInt n = 0;
#define SA(s, p) (a[n].name = (s), a[n].v = (p), a[n].len = sizeof(p), n++)
  SA("scene", h->scene);
  SA("scheme", h->scheme);
  SA("interp", h->interp);
  SA("move_velocity", h->move);
  SA("bc_left", h->bcl);
  SA("bc_right", h->bcr);
  SA("eos", h->eos);
#undef SA
  return n;
}

/* ---------------------------------------------------------------------------------------- */
/* writing                                                                                   */

/* wall time of the whole run so far (this process and the runs before a restart) */
static PetscLogDouble RunWallTime(PIC pic)
{
  PetscLogDouble now = 0;
  if (pic->wall0 > 0) (void)PetscTime(&now);
  return pic->wall + (pic->wall0 > 0 ? now - pic->wall0 : 0);
}

/*
   PICCheckpointWrite - writes the complete state to file (as file.tmp, renamed when complete).
   Collective.
*/
PetscErrorCode PICCheckpointWrite(PIC pic, const char file[])
{
  MPI_Comm            comm = PetscObjectComm((PetscObject)pic);
  PetscMPIInt         rank, size;
  PetscViewer         v;
  char                tmp[PETSC_MAX_PATH_LEN + 32], *opts = NULL, hex[32];
  PICCheckpointHeader h;
  RealAttr            ra[64];
  IntAttr             ia[16];
  LongAttr            la[8];
  StrAttr             sa[8];
  PetscInt            nra, nia, nla, nsa;
  int                 err = 0;

  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCall(PetscLogEventBegin(PIC_Checkpoint, pic, 0, 0, 0));
  PetscCall(PetscMemzero(&h, sizeof(h)));
  PetscCall(PetscStrncpy(h.scene, pic->scene.name, sizeof(h.scene)));
  PetscCall(PetscStrncpy(h.scheme, pic->scheme.name, sizeof(h.scheme)));
  PetscCall(PetscStrncpy(h.interp, pic->interp.name, sizeof(h.interp)));
  PetscCall(PetscStrncpy(h.move, PICMoveVelocities[pic->move], sizeof(h.move)));
  PetscCall(PetscStrncpy(h.bcl, PICBCTypes[pic->bc[0]], sizeof(h.bcl)));
  PetscCall(PetscStrncpy(h.bcr, PICBCTypes[pic->bc[1]], sizeof(h.bcr)));
  PetscCall(PetscStrncpy(h.eos, pic->eos.name, sizeof(h.eos)));
  PetscCheck(pic->scheme.ops.particles || !strcmp(pic->scheme.name, "lagrange"), comm, PETSC_ERR_SUP, "checkpoints of -pic_scheme %s are not available: only the particle schemes and lagrange write them", pic->scheme.name);
  h.version          = PIC_CHECKPOINT_VERSION;
  h.particles_scheme = pic->scheme.ops.particles;
  h.individual       = pic->scheme.ops.individual;
  h.pinf             = pic->eos.pinf;
  h.cells   = pic->cells;
  h.ppc     = pic->ppc;
  h.gridtype = pic->gridtype;
  h.regrids  = pic->nregrid;
  h.splits   = (long)pic->nsplit;
  h.merges   = (long)pic->nmerge;
  h.ranks   = size;
  PetscCall(TSGetStepNumber(pic->ts, &h.step));
  PetscCall(TSGetTime(pic->ts, &h.time));
  PetscCall(TSGetTimeStep(pic->ts, &h.dt));
  PetscCall(TSGetMaxTime(pic->ts, &h.tmax));
  h.reject  = pic->ts->reject;
  h.retries = pic->nretry;
  h.gamma   = pic->gamma;
  h.cfl     = pic->cfl;
  h.nu      = pic->nu;
  h.mu      = pic->mu;
  h.xmin    = pic->xmin;
  h.xmax    = pic->xmax;
  PetscCall(PetscArraycpy(&h.inflow[0][0], &pic->inflow[0][0], 6));
  h.mass0   = pic->mass0;
  h.energy0 = pic->energy0;
  h.wall    = RunWallTime(pic);
  {
    /* the open ends' counters live on the ranks of the ends: rank 0 (left), size-1 (right) */
    PetscReal e[2][5];
    for (PetscInt s = 0; s < 2; s++) {
      e[s][0] = pic->inmass[s];
      e[s][1] = pic->inmassc[s];
      e[s][2] = pic->inenergy[s];
      e[s][3] = pic->inenergyc[s];
      e[s][4] = pic->inshift[s];
    }
    PetscCallMPI(MPI_Bcast(e[0], 5, MPIU_REAL, 0, comm));
    PetscCallMPI(MPI_Bcast(e[1], 5, MPIU_REAL, size - 1, comm));
    for (PetscInt s = 0; s < 2; s++) {
      h.inm[s][0]  = e[s][0];
      h.inm[s][1]  = e[s][1];
      h.ine[s][0]  = e[s][2];
      h.ine[s][1]  = e[s][3];
      h.inshift[s] = e[s][4];
    }
  }
  {
    long loc[3] = {0, (long)pic->particlesteps, (long)pic->nfloor}, glob[3];
    if (pic->sw) {
      PetscInt n;
      PetscCall(DMSwarmGetLocalSize(pic->sw, &n));
      loc[0] = n;
    }
    PetscCallMPI(MPI_Allreduce(loc, glob, 3, MPI_LONG, MPI_SUM, comm));
    h.particles = glob[0];
    h.psteps    = glob[1];
    h.floors    = glob[2];
  }

  PetscCall(PetscSNPrintf(tmp, sizeof(tmp), "%s.tmp", file));
  PetscCall(PetscViewerHDF5Open(comm, tmp, FILE_MODE_WRITE, &v));
  {
    Vec F;
    PetscCall(PICGridGetFacesVec(pic, &F));
    PetscCall(WriteVec(v, F, "/checkpoint", "faces", PETSC_FALSE));
    PetscCall(VecDestroy(&F));
  }
  if (!pic->scheme.ops.particles) {
    Vec G;
    PetscCall(PICLagrangeGetZones(pic, &G, &h.lagxl, &h.lagvl));
    PetscCall(WriteVec(v, G, "/checkpoint", "zones", PETSC_FALSE));
  } else {
    Vec       c;
    PetscInt  n;
    PetscReal *a;
    PetscCall(DMSwarmGetLocalSize(pic->sw, &n));
    PetscCall(VecCreateMPI(comm, 1, PETSC_DETERMINE, &c));
    PetscCall(VecGetArray(c, &a));
    a[0] = (PetscReal)n;
    PetscCall(VecRestoreArray(c, &a));
    PetscCall(WriteVec(v, c, "/checkpoint", "particle_counts", PETSC_FALSE));
    PetscCall(VecGetArray(c, &a));
    a[0] = (PetscReal)pic->xs;
    PetscCall(VecRestoreArray(c, &a));
    PetscCall(WriteVec(v, c, "/checkpoint", "cell_starts", PETSC_FALSE));
    PetscCall(VecDestroy(&c));
    PetscCall(WriteVec(v, pic->acc, "/checkpoint", "acc", PETSC_FALSE));
    PetscCall(WriteVec(v, pic->emin, "/checkpoint", "emin", PETSC_FALSE));
    {
      const char *fields[5] = {DMSwarmPICField_coor, "m", "u", "e", "rho"}, *names[5] = {"x", "m", "u", "e", "rho"};
      for (PetscInt q = 0; q < (pic->scheme.ops.individual ? 5 : 4); q++) {
        Vec f;
        PetscCall(DMSwarmCreateGlobalVectorFromField(pic->sw, fields[q], &f));
        PetscCall(WriteVec(v, f, "/particles", names[q], PETSC_TRUE));
        PetscCall(DMSwarmDestroyGlobalVectorFromField(pic->sw, fields[q], &f));
      }
    }
  }
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "format", PETSC_STRING, PIC_CHECKPOINT_FORMAT));
  nsa = StrAttrs(&h, sa);
  for (PetscInt i = 0; i < nsa; i++) PetscCall(PetscViewerHDF5WriteAttribute(v, "/", sa[i].name, PETSC_STRING, sa[i].v));
  nia = IntAttrs(&h, ia);
  for (PetscInt i = 0; i < nia; i++) PetscCall(PetscViewerHDF5WriteAttribute(v, "/", ia[i].name, PETSC_INT, ia[i].v));
  nla = LongAttrs(&h, la);
  for (PetscInt i = 0; i < nla; i++) PetscCall(PetscViewerHDF5WriteAttribute(v, "/", la[i].name, PETSC_LONG, la[i].v));
  nra = RealAttrs(&h, ra);
  for (PetscInt i = 0; i < nra; i++) PetscCall(PetscViewerHDF5WriteAttribute(v, "/", ra[i].name, PETSC_REAL, ra[i].v));
  PetscCall(PetscOptionsGetAll(((PetscObject)pic)->options, &opts));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "options", PETSC_STRING, opts));
  PetscCall(PetscSNPrintf(hex, sizeof(hex), "%016llx", (unsigned long long)ChecksumString(opts)));
  PetscCall(PetscViewerHDF5WriteAttribute(v, "/", "options_checksum", PETSC_STRING, hex));
  PetscCall(PetscFree(opts));
  pic->ckcount++;
  /* hidden test hook: die in the middle of the write of checkpoint number K, leaving a partial
     FILE.tmp next to the previous complete checkpoint */
  if (pic->testfault.killck > 0 && pic->ckcount == pic->testfault.killck && !rank) (void)raise(SIGKILL);
  PetscCall(PetscViewerDestroy(&v));

  if (!rank) {
    /* on disk before it replaces the previous checkpoint, and the rename itself too */
    int fd = open(tmp, O_RDONLY);
    if (fd < 0 || fsync(fd)) err = errno ? errno : EIO;
    if (fd >= 0) (void)close(fd);
    if (!err && rename(tmp, file)) err = errno ? errno : EIO;
    if (!err) {
      char  dir[PETSC_MAX_PATH_LEN];
      char *slash;
      PetscCall(PetscStrncpy(dir, file, sizeof(dir)));
      slash = strrchr(dir, '/');
      if (slash) *(slash == dir ? slash + 1 : slash) = 0;
      else PetscCall(PetscStrncpy(dir, ".", sizeof(dir)));
      fd = open(dir, O_RDONLY);
      if (fd >= 0) {
        (void)fsync(fd);
        (void)close(fd);
      }
    }
  }
  PetscCallMPI(MPI_Bcast(&err, 1, MPI_INT, 0, comm));
  PetscCheck(!err, comm, PETSC_ERR_FILE_WRITE, "cannot write the checkpoint -pic_checkpoint_file '%s': %s", file, strerror(err));
  PetscCall(PetscInfo(pic, "checkpoint of step %" PetscInt_FMT " (t = %g) written to %s\n", h.step, (double)h.time, file));
  PetscCall(PetscLogEventEnd(PIC_Checkpoint, pic, 0, 0, 0));
  PetscFunctionReturn(0);
}

/* ---------------------------------------------------------------------------------------- */
/* options                                                                                   */

/* At set-up: the checkpoint file can be written (rank 0 creates and removes FILE.tmp) and is
   not the output file. Collective. */
PetscErrorCode PICCheckpointCheckWritable(PIC pic)
{
  MPI_Comm    comm = PetscObjectComm((PetscObject)pic);
  PetscMPIInt rank;
  int         err = 0;
  char        tmp[PETSC_MAX_PATH_LEN + 32];
  PetscBool   same;

  PetscFunctionBegin;
  if (!pic->ckrequested) PetscFunctionReturn(0);
  PetscCall(PetscStrcmp(pic->ckfile, pic->output, &same));
  PetscCheck(!same, comm, PETSC_ERR_ARG_INCOMP, "-pic_checkpoint_file '%s' is also the -pic_output file: give them different names", pic->ckfile);
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCall(PetscSNPrintf(tmp, sizeof(tmp), "%s.tmp", pic->ckfile));
  if (!rank) {
    struct stat st;
    FILE       *fp;
    if (!stat(pic->ckfile, &st) && S_ISDIR(st.st_mode)) err = EISDIR;
    else if (!(fp = fopen(tmp, "w"))) err = errno ? errno : 1;
    else {
      (void)fclose(fp);
      (void)remove(tmp);
    }
  }
  PetscCallMPI(MPI_Bcast(&err, 1, MPI_INT, 0, comm));
  PetscCheck(!err, comm, PETSC_ERR_FILE_OPEN, "cannot write -pic_checkpoint_file '%s': %s", pic->ckfile, strerror(err));
  PetscFunctionReturn(0);
}
