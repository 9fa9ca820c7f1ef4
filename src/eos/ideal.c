/* ideal - the ideal gas p = (gamma - 1) rho e, c^2 = gamma p / rho (-pic_gamma); the paper's
   equation of state (4), (26). A stiffened gas with p_inf = 0, evaluated inline. */
#include "../picimpl.h"

PetscErrorCode PICEOSCreate_Ideal(PIC pic)
{
  PetscFunctionBegin;
  PetscCall(PICEOSSetStiffenedGas(pic, 0.0));
  PetscFunctionReturn(0);
}
