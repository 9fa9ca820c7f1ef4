/* Private header of the checkpoint files: the attributes and checksums shared by the writer
   (checkpoint.c) and the reader (restart.c). */
#pragma once
#include "picimpl.h"
#include <petscviewerhdf5.h>
#include <stdint.h>

#define PIC_CHECKPOINT_FORMAT  "picgas-checkpoint"
#define PIC_CHECKPOINT_VERSION 2 /* 2: the grid's faces, its type and regrid counters */
#define PIC_CHECKPOINT_DEFAULT "picgas-checkpoint.h5"

/* splitmix64 finaliser */
static inline uint64_t Mix64(uint64_t z)
{
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

typedef struct {
  char      scene[64], scheme[64], interp[64], move[32], bcl[32], bcr[32], eos[64];
  PetscInt  version, cells, ppc, ranks, step, reject, retries, particles_scheme, individual, gridtype, regrids;
  long      particles, psteps, floors, splits, merges;
  PetscReal gamma, cfl, nu, mu, xmin, xmax, inflow[2][3];
  PetscReal time, dt, tmax, mass0, energy0, inm[2][2], ine[2][2], inshift[2], wall, lagxl, lagvl, pinf;
} PICCheckpointHeader;

typedef struct {
  const char *name;
  PetscReal  *v;
} RealAttr;

typedef struct {
  const char *name;
  PetscInt   *v;
} IntAttr;

typedef struct {
  const char *name;
  long       *v;
} LongAttr;

typedef struct {
  const char *name;
  char       *v;
  size_t      len;
} StrAttr;

PETSC_INTERN uint64_t       ChecksumAdd(uint64_t, const double *, PetscInt, PetscInt64);
PETSC_INTERN uint64_t       ChecksumString(const char *);
PETSC_INTERN PetscErrorCode VecChecksum(Vec, char[32]);
PETSC_INTERN PetscErrorCode WriteVec(PetscViewer, Vec, const char[], const char[], PetscBool);
PETSC_INTERN PetscErrorCode LoadVec(PetscViewer, Vec, const char[], const char[]);
PETSC_INTERN PetscInt       RealAttrs(PICCheckpointHeader *, RealAttr[]);
PETSC_INTERN PetscInt       IntAttrs(PICCheckpointHeader *, IntAttr[]);
PETSC_INTERN PetscInt       LongAttrs(PICCheckpointHeader *, LongAttr[]);
PETSC_INTERN PetscInt       StrAttrs(PICCheckpointHeader *, StrAttr[]);
