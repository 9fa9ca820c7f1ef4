/*
   volume - rho^{n+1} = rho^n / (1 + tau div u), the ratio of the cell's volume before the step
   to after it: the particles move with the face velocities, so that is the density change of
   the gas they carry, and it reaches the Rankine-Hugoniot jump where exp(-tau div u) lags by
   O(tau). Evaluated inline in the cell loop (src/schemes/pic/euler.c).
*/
#include "../picimpl.h"

PetscErrorCode PICDensityUpdateCreate_Volume(PIC pic)
{
  PetscFunctionBegin;
  pic->dupd.kind = PIC_DUPD_VOLUME;
  PetscCall(PetscStrncpy(pic->dupd.description, "1/(1 + tau div u), the cell's volume ratio", sizeof(pic->dupd.description)));
  PetscFunctionReturn(0);
}
