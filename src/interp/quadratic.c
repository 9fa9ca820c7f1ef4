/*
   quadratic - the paper's second variant, quadratic interpolation of the face velocities: in
   each cell c the parabola through its two faces whose value at the centre is the mean of the
   two three-face parabolas (c-3/2, c-1/2, c+1/2 and c-1/2, c+1/2, c+3/2) there, so that it is
   continuous (see src/schemes/pic/pass.c for why not the literal three nearest faces). Inlined into the
   fused particle pass (src/schemes/pic/pass.c, ParticleKernel() with quad = PETSC_TRUE); the faces one cell
   beyond the owned ones come through a ghost exchange in PICEulerStage().
*/
#include "../picimpl.h"

PetscErrorCode PICInterpolationCreate_Quadratic(PIC pic)
{
  PetscFunctionBegin;
  pic->interp.kind = PIC_KERNEL_QUADRATIC;
  PetscFunctionReturn(0);
}
