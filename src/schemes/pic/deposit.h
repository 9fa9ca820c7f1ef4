/* The particle method's deposit: the run of consecutive particles of one cell that the passes add
   into a cell's accumulators at once (pass.c, deposit.c), and the deposits outside the fused pass */
#pragma once
#include "../../picimpl.h"

/* Deposit sums of a run of consecutive particles in one cell, kept in registers */
typedef struct {
  PetscReal M, C, MU, MU2, ME, MP, Em;
} PICRun;

/* Adds a run into the accumulators of local cell l; the mass with its compensation (TwoSum,
   since the run may be larger than what the cell holds). */
static PIC_ALWAYS_INLINE void RunFlush(const PICRun *r, PetscReal *restrict A, PetscReal *restrict Em, PetscInt l)
{
  PetscReal      *a = A + l * PIC_NA;
  const PetscReal s = a[PIC_A_M] + r->M, bb = s - a[PIC_A_M];
  a[PIC_A_MC] += ((a[PIC_A_M] - (s - bb)) + (r->M - bb)) + r->C;
  a[PIC_A_M] = s;
  a[PIC_A_MU] += r->MU;
  a[PIC_A_MU2] += r->MU2;
  a[PIC_A_ME] += r->ME;
  a[PIC_A_MP] += r->MP;
  Em[l] = PetscMin(Em[l], r->Em);
}

static PIC_ALWAYS_INLINE void RunReset(PICRun *r)
{
  r->M = r->C = r->MU = r->MU2 = r->ME = r->MP = 0;
  r->Em                                        = PETSC_MAX_REAL;
}

/* deposit.c: after the fused pass, the general EOS's particle pressures; the gas entering through
   the open ends */
PETSC_INTERN PetscErrorCode PICDepositParticlePressures(PIC, PetscInt, PICFields *, PetscReal *);
PETSC_INTERN PetscErrorCode PICInflowParticles(PIC, PetscReal, PetscReal *, PetscReal *);
