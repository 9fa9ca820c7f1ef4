/* The staggered Lagrangian scheme (PIC_SCHEME_LAGRANGE): being written. */
#include "picimpl.h"

PetscErrorCode PICLagrangeSetUp(PIC pic)
{
  PetscFunctionBegin;
  SETERRQ(PetscObjectComm((PetscObject)pic), PETSC_ERR_SUP, "-pic_scheme lagrange is not available yet");
}
PetscErrorCode PICLagrangeStep(PIC pic, PetscReal tau, PetscBool *ok, PetscInt *bad)
{
  PetscFunctionBegin;
  SETERRQ(PetscObjectComm((PetscObject)pic), PETSC_ERR_SUP, "-pic_scheme lagrange is not available yet");
}
PetscErrorCode PICLagrangeToGrid(PIC pic)
{
  PetscFunctionBegin;
  SETERRQ(PetscObjectComm((PetscObject)pic), PETSC_ERR_SUP, "-pic_scheme lagrange is not available yet");
}
PetscErrorCode PICLagrangeTotals(PIC pic, PetscReal *m, PetscReal *e)
{
  PetscFunctionBegin;
  SETERRQ(PetscObjectComm((PetscObject)pic), PETSC_ERR_SUP, "-pic_scheme lagrange is not available yet");
}
PetscErrorCode PICLagrangeView(PIC pic, PetscViewer v)
{
  PetscFunctionBegin;
  SETERRQ(PetscObjectComm((PetscObject)pic), PETSC_ERR_SUP, "-pic_scheme lagrange is not available yet");
}
PetscErrorCode PICLagrangeDestroy(PIC pic)
{
  PetscFunctionBegin;
  PetscFunctionReturn(0);
}
