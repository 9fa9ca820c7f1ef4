/*
   noh - W. F. Noh's problem in planar geometry (J. Comput. Phys. 72, 1987): cold gas,
   rho0 = 1, p0 = 1e-6, runs at u0 = -1 into a rigid wall at x = 0; gamma 5/3, domain [0, 1],
   an inflow end at x = 1 that feeds in the same state (1, -1, 1e-6), final time 0.6, 200 cells,
   viscosity (0.5, 2). The usual failure is "wall heating": too high an energy, too low a
   density in the first cells at the wall.

   Exact solution: a shock leaves the wall at speed D; behind it the gas is at rest (u = 0),
   ahead of it the initial state. With U = -u0 > 0, the post-shock state (rho1, 0, p1) and the
   jump conditions across the shock x = D t, in the lab frame (gas at -U ahead, 0 behind):

     mass      rho0 (U + D) = rho1 D                      so  rho1 = rho0 (U + D)/D
     momentum  p1 = p0 + rho0 (U + D) U
     energy    e1 - e0 = (p0 + p1)/2 (1/rho0 - 1/rho1)   (Hugoniot), e = p/((gamma - 1) rho)

   Since 1/rho0 - 1/rho1 = U/(rho0 (U + D)), substituting the first two in the third and
   multiplying by (gamma - 1) rho0 (U + D) gives

     (U + D) (D - (gamma - 1) U/2) = gamma p0/rho0 = c0^2,  i.e.
     D^2 + (3 - gamma)/2 U D - ((gamma - 1)/2 U^2 + c0^2) = 0,
     D = ( -(3 - gamma) U/2 + sqrt( ((3 - gamma) U/2)^2 + 2 (gamma - 1) U^2 + 4 c0^2 ) ) / 2.

   For cold gas (c0 = 0) the root is D = (gamma - 1) U/2 (as ((3-g)/2)^2 + 2(g-1) = ((g+1)/2)^2),
   so rho1 = rho0 (gamma + 1)/(gamma - 1), p1 = rho0 U^2 (gamma + 1)/2, e1 = U^2/2 (all the
   kinetic energy becomes internal energy). For gamma 5/3: D = 1/3, rho1 = 4, p1 = 4/3,
   e1 = 1/2; with p0 = 1e-6 the roots above give D = 0.33333458, rho1 = 3.9999888,
   p1 = 1.3333356 (the same as the exact Riemann solver for the wall's mirror problem
   L (1, 1, 1e-6), R (1, -1, 1e-6)). The exact function uses the roots with the scene's p0.
*/
#include "../picimpl.h"

static const PetscReal NohRho0 = 1.0, NohU0 = -1.0, NohP0 = 1e-6;

static PetscErrorCode NohInitial(PIC pic, PetscInt n, const PetscReal x[], PetscReal rho[], PetscReal u[], PetscReal e[], void *ctx)
{
  PetscFunctionBegin;
  for (PetscInt k = 0; k < n; k++) {
    rho[k] = NohRho0;
    u[k]   = NohU0;
    e[k]   = NohP0; /* the pressure, turned into e below */
  }
  PetscCall(PICEOSComputeEnergy(pic, n, rho, e, e));
  PetscFunctionReturn(0);
}

static PetscErrorCode NohExact(PIC pic, PetscReal t, PetscInt n, const PetscReal x[], PetscReal rho[], PetscReal u[], PetscReal p[], void *ctx)
{
  PetscReal g, xmin, U = -NohU0, c2, b, D, rho1, p1, pinf;
  PetscBool stiff;

  PetscFunctionBegin;
  PetscCall(PICEOSGetStiffenedGas(pic, &stiff, &g, &pinf));
  PetscCheck(stiff && pinf == 0, PetscObjectComm((PetscObject)pic), PETSC_ERR_SUP, "scene 'noh': the exact solution is the ideal gas's; use -pic_eos ideal, or -pic_reference none");
  PetscCall(PICGetDomain(pic, &xmin, NULL));
  c2   = g * NohP0 / NohRho0;
  b    = 0.5 * (3.0 - g) * U;
  D    = 0.5 * (-b + PetscSqrtReal(b * b + 2.0 * (g - 1.0) * U * U + 4.0 * c2));
  rho1 = NohRho0 * (U + D) / D;
  p1   = NohP0 + NohRho0 * (U + D) * U;
  for (PetscInt k = 0; k < n; k++) {
    const PetscBool behind = (PetscBool)(x[k] - xmin < D * t);
    rho[k]                 = behind ? rho1 : NohRho0;
    u[k]                   = behind ? 0.0 : NohU0;
    p[k]                   = behind ? p1 : NohP0;
  }
  PetscFunctionReturn(0);
}

PetscErrorCode PICSceneCreate_Noh(PIC pic)
{
  const PetscReal w[3] = {NohRho0, NohU0, NohP0};

  PetscFunctionBegin;
  PetscCall(PICSetDomain(pic, 0.0, 1.0));
  PetscCall(PICSetFinalTime(pic, 0.6));
  PetscCall(PICSetGamma(pic, 5.0 / 3.0));
  PetscCall(PICSetCells(pic, 200));
  PetscCall(PICSetViscosity(pic, 0.5, 2.0));
  PetscCall(PICSetInflowState(pic, 1, w));
  PetscCall(PICSetBoundary(pic, PIC_BC_WALL, PIC_BC_INFLOW));
  PetscCall(PICSceneSetInitial(pic, NohInitial, NULL));
  PetscCall(PICSceneSetExact(pic, NohExact, NULL));
  PetscFunctionReturn(0);
}
