/* Expansion into vacuum: gas (rho, u, p) = (1, 0, 1) on [0, 0.5], no particles on (0.5, 1],
   gamma 1.4, t = 0.05 (the front, moving at 2c/(gamma-1) = 5.92, is then at x = 0.796).
   It exercises empty cells; the exact solution is a rarefaction fan ending at the vacuum
   front. */
#include "shocktube.h"

PetscErrorCode PICSceneCreate_Vacuum(PIC pic)
{
  const PICPrimitive L = {1.0, 0.0, 1.0}, R = {0.0, 0.0, 0.0};

  PetscFunctionBegin;
  PetscCall(PICSetDomain(pic, 0.0, 1.0));
  PetscCall(PICSetFinalTime(pic, 0.05));
  PetscCall(PICSetGamma(pic, 1.4));
  PetscCall(PICSetCells(pic, 200));
  PetscCall(PICSetViscosity(pic, 0.5, 2.0));
  PetscCall(PICSceneSetShockTube(pic, L, R, 0.5));
  PetscFunctionReturn(0);
}
