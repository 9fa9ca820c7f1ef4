/*
   stiffened - the stiffened gas p = (gamma - 1) rho e - gamma p_inf (Harlow and Amsden; a
   common model of water with gamma = 4.4, p_inf = 6e8 Pa), c^2 = gamma (p + p_inf) / rho.

   Options:
+  -pic_gamma <g>     - gamma (the object's)
-  -pic_eos_pinf <p>  - p_inf >= 0 (0: the ideal gas, the same numbers bit for bit)

   With p' = p + p_inf and E' = E - p_inf the Euler equations of a stiffened gas are those of an
   ideal gas in (rho, u, p'): the exact Riemann solution is the ideal one with the pressures
   shifted by p_inf (used by the shock-tube scenes' exact solutions). The cell pressure of the
   individual scheme (21) stays exact: p is affine in rho e.
*/
#include "../picimpl.h"

static PetscErrorCode StiffenedSetFromOptions(PIC pic, PetscOptionItems *PetscOptionsObject, void *ctx)
{
  PetscReal pinf = pic->eos.pinf;
  PetscBool set;

  PetscFunctionBegin;
  PetscOptionsHeadBegin(PetscOptionsObject, "Stiffened gas equation of state");
  PetscCall(PICOptionsReal(PetscOptionsObject, "-pic_eos_pinf", "p_inf of the stiffened gas p = (gamma-1) rho e - gamma p_inf, >= 0", "PICEOSSetStiffenedGas", &pinf, &set, "p_inf >= 0"));
  PetscOptionsHeadEnd();
  if (set) PetscCall(PICEOSSetStiffenedGas(pic, pinf)); /* which checks it */
  PetscFunctionReturn(0);
}

PetscErrorCode PICEOSCreate_Stiffened(PIC pic)
{
  PetscFunctionBegin;
  PetscCall(PICEOSSetStiffenedGas(pic, 0.0));
  PetscCall(PICEOSSetSetFromOptions(pic, StiffenedSetFromOptions));
  PetscFunctionReturn(0);
}
