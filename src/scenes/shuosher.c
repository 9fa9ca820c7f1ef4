/*
   shuosher - Shu and Osher's shock-entropy wave interaction (C.-W. Shu, S. Osher, J. Comput.
   Phys. 83, 1989, example 8): a Mach 3 shock at x = -4 runs right into a density wave,

$  x < -4:  (rho, u, p) = (3.857143, 2.629369, 10.33333)
$  x >= -4: rho = 1 + 0.2 sin(5 x), u = 0, p = 1

   on [-5, 5], gamma 1.4, final time 1.8, 400 cells, viscosity (0.5, 2). The left end is an
   inflow end that feeds in the post-shock state, the right end (gas at rest) an outflow end.
   Behind the shock the density wave is compressed into short waves of larger amplitude that a
   diffusive scheme damps: the test of resolution. No exact solution: the reference is the
   Lagrangian scheme (-pic_scheme lagrange) on a fine grid.
*/
#include "../picimpl.h"

static const PetscReal ShuOsherX0 = -4.0, ShuOsherL[3] = {3.857143, 2.629369, 10.33333};

static PetscErrorCode ShuOsherInitial(PIC pic, PetscInt n, const PetscReal x[], PetscReal rho[], PetscReal u[], PetscReal e[], void *ctx)
{
  PetscFunctionBegin;
  for (PetscInt k = 0; k < n; k++) {
    const PetscBool left = (PetscBool)(x[k] < ShuOsherX0);
    rho[k]               = left ? ShuOsherL[0] : 1.0 + 0.2 * PetscSinReal(5.0 * x[k]);
    u[k]                 = left ? ShuOsherL[1] : 0.0;
    e[k]                 = left ? ShuOsherL[2] : 1.0; /* the pressure, turned into e below */
  }
  PetscCall(PICEOSComputeEnergy(pic, n, rho, e, e));
  PetscFunctionReturn(0);
}

PetscErrorCode PICSceneCreate_ShuOsher(PIC pic)
{
  PetscFunctionBegin;
  PetscCall(PICSetDomain(pic, -5.0, 5.0));
  PetscCall(PICSetFinalTime(pic, 1.8));
  PetscCall(PICSetGamma(pic, 1.4));
  PetscCall(PICSetCells(pic, 400));
  PetscCall(PICSetViscosity(pic, 0.5, 2.0));
  PetscCall(PICSetInflowState(pic, 0, ShuOsherL));
  PetscCall(PICSetBoundary(pic, PIC_BC_INFLOW, PIC_BC_OUTFLOW));
  PetscCall(PICSceneSetInitial(pic, ShuOsherInitial, NULL));
  PetscFunctionReturn(0);
}
