/*
   none - no artificial viscosity: w = 0 (for smooth flows; shocks then ring). Written as a
   routine on arrays, the form a registered viscosity takes, so that path is exercised by a
   built-in too (it gives the same numbers as "standard" with nu = mu = 0).
*/
#include "../picimpl.h"

static PetscErrorCode ViscosityNone(PIC pic, PetscInt n, const PetscReal rho[], const PetscReal c[], const PetscReal D[], PetscReal w[], PetscReal s[], void *ctx)
{
  PetscFunctionBegin;
  for (PetscInt i = 0; i < n; i++) w[i] = s[i] = 0.0;
  PetscFunctionReturn(0);
}

PetscErrorCode PICViscosityCreate_None(PIC pic)
{
  PetscFunctionBegin;
  PetscCall(PICViscositySetFunction(pic, ViscosityNone, NULL));
  PetscFunctionReturn(0);
}
