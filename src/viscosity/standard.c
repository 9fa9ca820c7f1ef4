/*
   standard - the paper's artificial viscosity (13)-(16):
       w = 0.5 nu rho c (|D| - D) + 0.5 mu rho |D| (|D| - D)
   with D the velocity jump across the cell (non-zero only in compression), nu and mu from
   -pic_visc_linear and -pic_visc_quadratic (PICSetViscosity()). Evaluated inline in the cell
   loops (src/schemes/pic/euler.c, src/schemes/lagrange/lagrange.c); its signal speed in the time step is 2 (nu c + mu |D|).
*/
#include "../picimpl.h"

PetscErrorCode PICViscosityCreate_Standard(PIC pic)
{
  PetscFunctionBegin;
  pic->visc.standard = PETSC_TRUE;
  PetscFunctionReturn(0);
}
