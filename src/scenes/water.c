/*
   water - a shock tube in water as a stiffened gas, p = (gamma - 1) rho e - gamma p_inf with
   gamma = 4.4, p_inf = 6e8 Pa (the usual fit), in units of 1000 kg/m^3, 1e9 Pa and 1000 m/s
   (so p_inf = 0.6, lengths in m, times in ms):

$  x < 0.5:  (rho, u, p) = (1, 0, 1)       water at 1 GPa
$  x >= 0.5: (rho, u, p) = (1, 0, 1e-4)    water at 1 bar

   on [0, 1] between walls, final time 0.15, 200 cells, viscosity (0.5, 2), -pic_eos
   stiffened with -pic_eos_pinf 0.6. A rarefaction runs left (head at -2.653, tail at -2.028),
   a shock right (speed 1.967); star state p* = 0.4558, u* = 0.2316, rho* = 0.9098 left and
   1.1334 right of the contact. At t = 0.15 the waves span [0.102, 0.795]. The density changes
   by under 15 % while the pressure changes by four orders of magnitude, the regime where the counting noise of the cell density
   M_i/h drives the pressure of the classic scheme (c^2 rho dM/M = 2.6 dM/M) and the
   individual particle densities matter.

   Exact solution: the ideal-gas Riemann solution of the states with p + p_inf (PICSceneRiemannSample()).
*/
#include "shocktube.h"

PetscErrorCode PICSceneCreate_Water(PIC pic)
{
  const PICPrimitive L = {1.0, 0.0, 1.0}, R = {1.0, 0.0, 1e-4};

  PetscFunctionBegin;
  PetscCall(PICSetDomain(pic, 0.0, 1.0));
  PetscCall(PICSetFinalTime(pic, 0.15));
  PetscCall(PICSetGamma(pic, 4.4));
  PetscCall(PICSetCells(pic, 200));
  PetscCall(PICSetViscosity(pic, 0.5, 2.0));
  PetscCall(PICSetEOSType(pic, "stiffened"));
  PetscCall(PICEOSSetStiffenedGas(pic, 0.6));
  PetscCall(PICSceneSetShockTube(pic, L, R, 0.5));
  PetscFunctionReturn(0);
}
