/*
   Set-up: the particles fit in the memory this process can get. Without this check, a run that
   is too large for the machine is killed by the kernel's out-of-memory killer (no message at
   all, as Linux overcommits memory) or fails deep inside DMSwarm; with it, the run stops before
   it starts with one line that says how much it needs and how much there is.
*/
#include "picimpl.h"
#include <sys/resource.h>
#include <unistd.h>

/* Bytes per particle at their peak, in particle creation: the scheme's nfields swarm fields
   (x m u e, rho for the individual scheme; DMSwarm's own rank and id), the four creation arrays
   of the scene's initial state, and the per-particle buffers of the exchange and the sort */
static double PICBytesPerParticle(PetscInt nfields)
{
  const double fields = 8.0 * nfields + 4 + 8;
  return fields + 4 * 8.0 + 16;
}

/* Memory this process can still get, in bytes: the address-space limit (ulimit -v) less what it
   maps now, and its share of the node's available memory and free swap */
static double PICAvailableMemory(MPI_Comm comm)
{
  double        avail = 1e300;
  struct rlimit rl;
  FILE         *fp;

  if (!getrlimit(RLIMIT_AS, &rl) && rl.rlim_cur != RLIM_INFINITY) {
    unsigned long pages = 0;
    double        used  = 0;
    if ((fp = fopen("/proc/self/statm", "r"))) {
      if (fscanf(fp, "%lu", &pages) == 1) used = (double)pages * (double)sysconf(_SC_PAGESIZE);
      fclose(fp);
    }
    avail = PetscMin(avail, (double)rl.rlim_cur - used);
  }
  if ((fp = fopen("/proc/meminfo", "r"))) {
    char          line[256], key[64];
    unsigned long kb;
    double        node  = 0;
    PetscBool     found = PETSC_FALSE;
    while (fgets(line, sizeof(line), fp)) {
      if (sscanf(line, "%63s %lu", key, &kb) != 2) continue;
      if (!strcmp(key, "MemAvailable:") || !strcmp(key, "SwapFree:")) {
        node += 1024.0 * (double)kb;
        found = PETSC_TRUE;
      }
    }
    fclose(fp);
    if (found) {
      MPI_Comm    shm;
      PetscMPIInt nlocal = 1;
      if (MPI_Comm_split_type(comm, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &shm) == MPI_SUCCESS) {
        MPI_Comm_size(shm, &nlocal);
        MPI_Comm_free(&shm);
      }
      avail = PetscMin(avail, node / nlocal);
    }
  }
  return avail;
}

/* PICCheckMemory - stops the set-up of a run whose particles (of nfields fields each) would not
   fit; called by the particle method's set-up checks (collective) */
PetscErrorCode PICCheckMemory(PIC pic, PetscInt nfields)
{
  MPI_Comm    comm = PetscObjectComm((PetscObject)pic);
  PetscMPIInt size;
  double      per, need, avail, mine, ppc;

  PetscFunctionBegin;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  per = PICBytesPerParticle(nfields);
  /* splitting (-pic_ppc_min) can make up to twice its bound in a cell */
  ppc  = PetscMax((double)pic->ppc, 2.0 * (double)pic->ppcmin);
  need = per * ppc * PetscCeilReal((double)pic->cells / size);
  mine = PICAvailableMemory(comm);
  PetscCallMPI(MPI_Allreduce(&mine, &avail, 1, MPI_DOUBLE, MPI_MIN, comm));
  PetscCheck(need <= avail, comm, PETSC_ERR_MEM,
             "out of memory: -pic_da_grid_x %" PetscInt_FMT " with %s %" PetscInt_FMT " needs about %.3g GiB on each of %d ranks for its particles (%.0f bytes each), %s%.3g GiB is available to each: give fewer cells or particles per cell, or more ranks on more machines",
             pic->cells, ppc > pic->ppc ? "-pic_ppc_min" : "-pic_ppc", ppc > pic->ppc ? pic->ppcmin : pic->ppc, need / 1073741824.0, size, per, avail < 1 ? "no more than " : "only ", PetscMax(avail, 0) / 1073741824.0);
  PetscFunctionReturn(0);
}
