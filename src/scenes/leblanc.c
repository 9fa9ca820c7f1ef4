/*
   leblanc - LeBlanc's shock tube, an extreme Riemann problem (ratio of pressures 1e9, of
   densities 1e3): gamma 5/3 on [0, 9], the diaphragm at x0 = 3,

$  left  rho = 1,    u = 0, e = 0.1  (p = (gamma - 1) rho e = 1/15)
$  right rho = 1e-3, u = 0, e = 1e-7 (p = 2/3 1e-10)

   final time 6, outflow at both ends (the gas is at rest next to them and no wave reaches them:
   at t = 6 the rarefaction's head is at x = 1.0, the shock at x = 7.97), 900 cells, viscosity
   (0.5, 2), exact solution by PICRiemannSample(). Star state: p* = 5.156e-4, u* = 0.6218,
   rho* = 0.05408 left and 0.004 (four times the right density) right of the contact.

   A standard test of Lagrangian and ALE hydrodynamics codes: the internal energy next to the
   contact (an overshoot there is the usual failure) and the position of the shock are the hard
   part. The states are fixed as pressures with gamma 5/3; with another -pic_gamma the
   energies are no longer 0.1 and 1e-7.
*/
#include "shocktube.h"

PetscErrorCode PICSceneCreate_Leblanc(PIC pic)
{
  const PetscReal    g = 5.0 / 3.0;
  const PICPrimitive L = {1.0, 0.0, (g - 1.0) * 1.0 * 0.1}, R = {1e-3, 0.0, (g - 1.0) * 1e-3 * 1e-7};

  PetscFunctionBegin;
  PetscCall(PICSetDomain(pic, 0.0, 9.0));
  PetscCall(PICSetFinalTime(pic, 6.0));
  PetscCall(PICSetGamma(pic, g));
  PetscCall(PICSetCells(pic, 900));
  PetscCall(PICSetViscosity(pic, 0.5, 2.0));
  PetscCall(PICSetBoundary(pic, PIC_BC_OUTFLOW, PIC_BC_OUTFLOW));
  PetscCall(PICSceneSetShockTube(pic, L, R, 3.0));
  PetscFunctionReturn(0);
}
