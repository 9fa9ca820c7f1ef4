/* Woodward-Colella blast waves (J. Comput. Phys. 54, 1984), the paper's test: gamma 1.4,
   rho = 1, u = 0 on [0,1], p = 1000 for x <= 0.1, 0.01 in between, 100 for x >= 0.9,
   rigid walls, t = 0.038. */
#include "../picimpl.h"

static PetscErrorCode BlastwaveInitial(PIC pic, PetscInt n, const PetscReal x[], PetscReal rho[], PetscReal u[], PetscReal e[], void *ctx)
{
  PetscFunctionBegin;
  for (PetscInt k = 0; k < n; k++) {
    rho[k] = 1.0;
    u[k]   = 0.0;
    e[k]   = x[k] <= 0.1 ? 1000.0 : (x[k] >= 0.9 ? 100.0 : 0.01); /* the pressure, turned into e below */
  }
  PetscCall(PICEOSComputeEnergy(pic, n, rho, e, e));
  PetscFunctionReturn(0);
}

PetscErrorCode PICSceneCreate_Blastwave(PIC pic)
{
  PetscFunctionBegin;
  PetscCall(PICSetDomain(pic, 0.0, 1.0));
  PetscCall(PICSetFinalTime(pic, 0.038));
  PetscCall(PICSetGamma(pic, 1.4));
  PetscCall(PICSetCells(pic, 400));
  PetscCall(PICSetViscosity(pic, 0.5, 2.0));
  PetscCall(PICSceneSetInitial(pic, BlastwaveInitial, NULL));
  PetscFunctionReturn(0);
}
