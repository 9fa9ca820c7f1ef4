/*
   classic - Harlow's particle-in-cell scheme: the cell pressure p_i = p(rho_i, e_i) from the
   cell density M_i/h_i (8) and the cell energy (22). The step is the particle method shared
   with "individual" (src/schemes/pic/: euler.c the Eulerian stage, pass.c the fused particle pass).
*/
#include "../picimpl.h"

PetscErrorCode PICSchemeCreate_Classic(PIC pic)
{
  PetscFunctionBegin;
  PetscCall(PICSchemeSetParticleMethod(pic, PETSC_FALSE));
  PetscFunctionReturn(0);
}
