/* Sod's shock tube: (rho, u, p) = (1, 0, 1) left and (0.125, 0, 0.1) right of x = 0.5,
   gamma 1.4, t = 0.2; the exact solution gives the L1 error. */
#include "shocktube.h"

PetscErrorCode PICSceneCreate_Sod(PIC pic)
{
  const PICPrimitive L = {1.0, 0.0, 1.0}, R = {0.125, 0.0, 0.1};

  PetscFunctionBegin;
  PetscCall(PICSetDomain(pic, 0.0, 1.0));
  PetscCall(PICSetFinalTime(pic, 0.2));
  PetscCall(PICSetGamma(pic, 1.4));
  PetscCall(PICSetCells(pic, 200));
  PetscCall(PICSetViscosity(pic, 0.5, 2.0));
  PetscCall(PICSceneSetShockTube(pic, L, R, 0.5));
  PetscFunctionReturn(0);
}
