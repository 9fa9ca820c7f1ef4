/*
   jacobian - rho^{n+1} = rho^n / (1 + tau v'(x_k)), the Jacobian of the particle's own move
   x -> x + tau v(x) with the interpolated velocity v that moves it: the particle's volume
   m_k/rho_k is then carried exactly as the space between its neighbours is, for every
   interpolant. With linear interpolation v' is the cell's (U_{i+1/2} - U_{i-1/2}) / h_i and
   this is the volume update bit for bit (the cell's factor); with the quadratic kernel v' varies
   along the cell and the factor is evaluated per particle in the particle pass
   (src/schemes/pic/pass.c); a registered kernel supplies v' itself
   (PICInterpolationSetDerivative()).
*/
#include "../picimpl.h"

PetscErrorCode PICDensityUpdateCreate_Jacobian(PIC pic)
{
  PetscFunctionBegin;
  pic->dupd.kind = PIC_DUPD_JACOBIAN;
  PetscCall(PetscStrncpy(pic->dupd.description, "1/(1 + tau v'(x_k)), the Jacobian of the particle's move", sizeof(pic->dupd.description)));
  PetscFunctionReturn(0);
}
