/*
   individual - the particle-in-cell scheme with individual particle densities (Vydrin and
   Senchukov): every particle carries rho_k, advanced by rho_k <- rho_k exp(-tau div u) (25);
   the cell pressure is the mass average of the particle pressures p(rho_k, e_k) (21), (26).

   For an equation of state that is a stiffened gas (ideal, stiffened: p affine in rho e) the
   mass average is exact from the deposited sum of m_k rho_k e_k,
       p_i = (gamma - 1) sum(m_k rho_k e_k) / M_i - gamma p_inf,
   fused into the particle pass. For any other EOS the particle pressures are computed by one
   call of the EOS over the arrays of all local particles after the pass, and sum(m_k p_k) is
   deposited in a second pass over the particles (see src/schemes/pic/pass.c).
*/
#include "../picimpl.h"

PetscErrorCode PICSchemeCreate_Individual(PIC pic)
{
  PetscFunctionBegin;
  PetscCall(PICSchemeSetParticleMethod(pic, PETSC_TRUE));
  PetscFunctionReturn(0);
}
