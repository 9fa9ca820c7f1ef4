/*
   exp - the paper's particle density update (25): rho^{n+1} = rho^n exp(-tau div u), with
   div u = (U_{i+1/2} - U_{i-1/2}) / h_i from the move face velocities. Evaluated inline in the
   cell loop (src/schemes/pic/euler.c).
*/
#include "../picimpl.h"

PetscErrorCode PICDensityUpdateCreate_Exp(PIC pic)
{
  PetscFunctionBegin;
  pic->dupd.kind = PIC_DUPD_EXP;
  PetscCall(PetscStrncpy(pic->dupd.description, "exp(-tau div u) (25)", sizeof(pic->dupd.description)));
  PetscFunctionReturn(0);
}
