/* Private header of the checkpoint files: the attributes and checksums shared by the writer
   (checkpoint.c) and the file check (restart_check.c) and the load (restart.c). */
#pragma once
#include "picimpl.h"
#include <petscviewerhdf5.h>
#include <stdint.h>

#define PIC_CHECKPOINT_FORMAT  "picgas-checkpoint"
#define PIC_CHECKPOINT_VERSION 3 /* 2: the grid's faces, its type and regrid counters; 3: attributes_checksum */
#define PIC_CHECKPOINT_VERSION_MIN 2 /* the oldest version read (without the attributes' checksum) */
#define PIC_CHECKPOINT_DEFAULT "picgas-checkpoint.h5"

/* splitmix64 finaliser */
static inline uint64_t Mix64(uint64_t z)
{
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

typedef struct _n_PICCheckpointHeader {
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
PETSC_INTERN PetscErrorCode PICChecksumWithName(const char[], const char[], char[32]);
PETSC_INTERN PetscErrorCode WriteVec(PetscViewer, Vec, const char[], const char[], PetscBool);
PETSC_INTERN PetscErrorCode LoadVec(PetscViewer, Vec, const char[], const char[]);
/* v as group/name (native: a plain 1D dataset, for swarm Vecs) with its checksum hex */
PETSC_INTERN PetscErrorCode ViewWithChecksum(PetscViewer, Vec, const char[], const char[], PetscBool, const char[]);
PETSC_INTERN PetscInt       RealAttrs(PICCheckpointHeader *, RealAttr[]);
PETSC_INTERN PetscInt       IntAttrs(PICCheckpointHeader *, IntAttr[]);
PETSC_INTERN PetscInt       LongAttrs(PICCheckpointHeader *, LongAttr[]);
PETSC_INTERN PetscInt       StrAttrs(PICCheckpointHeader *, StrAttr[]);

/* The checksum of the root attributes of the header (name and value of each: the bit pattern of a
   number, the characters of a string), written as attributes_checksum: a changed attribute is
   found as a changed dataset value is */
static inline uint64_t PICHeaderChecksum(PICCheckpointHeader *h)
{
  RealAttr ra[64];
  IntAttr  ia[16];
  LongAttr la[8];
  StrAttr  sa[8];
  PetscInt nra = RealAttrs(h, ra), nia = IntAttrs(h, ia), nla = LongAttrs(h, la), nsa = StrAttrs(h, sa);
  uint64_t sum = 0, b;

  for (PetscInt i = 0; i < nra; i++) {
    double d = (double)*ra[i].v;
    memcpy(&b, &d, sizeof(b));
    sum += Mix64(ChecksumString(ra[i].name) ^ Mix64(b));
  }
  for (PetscInt i = 0; i < nia; i++) sum += Mix64(ChecksumString(ia[i].name) ^ Mix64((uint64_t)(int64_t)*ia[i].v + 1));
  for (PetscInt i = 0; i < nla; i++) sum += Mix64(ChecksumString(la[i].name) ^ Mix64((uint64_t)(int64_t)*la[i].v + 2));
  for (PetscInt i = 0; i < nsa; i++) sum += Mix64(ChecksumString(sa[i].name) ^ Mix64(ChecksumString(sa[i].v) + 3));
  return sum;
}
