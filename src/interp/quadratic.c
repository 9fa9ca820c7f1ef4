/*
   quadratic - the face velocity at a particle interpolated by the parabola through the three
   faces nearest to it (c-3/2, c-1/2, c+1/2 in the left half of cell c, c-1/2, c+1/2, c+3/2 in
   the right half; the paper's second variant, slightly more accurate). Inlined into the fused
   particle pass (particles.c, ParticleKernel() with quad = PETSC_TRUE); the faces one cell
   beyond the owned ones come through a ghost exchange in PICEulerStage().
*/
#include "../picimpl.h"

PetscErrorCode PICInterpolationCreate_Quadratic(PIC pic)
{
  PetscFunctionBegin;
  pic->interp.kind = PIC_KERNEL_QUADRATIC;
  PetscFunctionReturn(0);
}
