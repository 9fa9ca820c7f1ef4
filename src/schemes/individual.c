/*
   individual - the particle-in-cell scheme with individual particle densities (Vydrin and
   Senchukov): every particle carries rho_k, advanced by the density update
   (-pic_density_update: by default the Jacobian of its own move, 1/(1 + tau v'(x_k)); the
   paper's exp(-tau div u) (25)); the cell pressure is an average of the particle pressures
   p(rho_k, e_k) (26) (-pic_pressure_average: by default weighted by the particle volumes
   m_k/rho_k; the paper's mass average (21)), and the cell's energy change is shared by the
   particle volumes, where the viscosity works with the particles relaxed toward one pressure
   (by default), or as the paper's one specific increment (-pic_energy_exchange).

   For an equation of state that is a stiffened gas (ideal, stiffened: p affine in rho e) the
   averages are exact from deposited sums, of m_k rho_k e_k (mass) or of m_k/rho_k (volume),
       p_i = (gamma - 1) sum(m_k rho_k e_k) / M_i - gamma p_inf,
       p_i = (gamma - 1) sum(m_k e_k) / sum(m_k/rho_k) - gamma p_inf,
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
