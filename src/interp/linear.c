/*
   linear - the face velocity at a particle interpolated linearly between the two faces of its
   cell, U_{i-1/2} + (U_{i+1/2} - U_{i-1/2}) xi, xi the particle's position in the cell in [0, 1)
   (the paper's first variant). The formula is inlined into the fused particle pass
   (src/schemes/pic/pass.c, ParticleKernel() with quad = PETSC_FALSE); this file only names it.
*/
#include "../picimpl.h"

PetscErrorCode PICInterpolationCreate_Linear(PIC pic)
{
  PetscFunctionBegin;
  pic->interp.kind = PIC_KERNEL_LINEAR;
  PetscFunctionReturn(0);
}
