/*
   A scene registered from outside the library, through the public API only: an acoustic pulse
   in a periodic box (isentropic, no shocks, so no viscosity). Used by tests/test_external_scene.py.

     picgas-test-scene -pic_scene pulse [other -pic_ options]
*/
#include <picgas.h>

static PetscErrorCode PulseInitial(PIC pic, PetscInt n, const PetscReal x[], PetscReal rho[], PetscReal u[], PetscReal e[], void *ctx)
{
  const PetscReal *amp = (const PetscReal *)ctx;
  PetscReal        g;

  PetscFunctionBegin;
  PetscCall(PICGetGamma(pic, &g));
  for (PetscInt k = 0; k < n; k++) {
    const PetscReal s = (x[k] - 0.5) / 0.05;
    rho[k]            = 1.0 + *amp * PetscExpReal(-s * s);
    u[k]              = 0.0;
    e[k]              = PetscPowReal(rho[k], g) / ((g - 1.0) * rho[k]); /* p = rho^gamma */
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode PulseOptions(PIC pic, PetscOptionItems *PetscOptionsObject, void *ctx)
{
  PetscReal *amp = (PetscReal *)ctx;

  PetscFunctionBegin;
  PetscOptionsHeadBegin(PetscOptionsObject, "Pulse scene (registered by the test program)");
  PetscCall(PetscOptionsReal("-pic_pulse_amplitude", "Relative density amplitude of the pulse", "", *amp, amp, NULL));
  PetscOptionsHeadEnd();
  PetscCheck(*amp > -1, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-pic_pulse_amplitude %g is out of range: need > -1", (double)*amp);
  PetscFunctionReturn(0);
}

static PetscErrorCode PulseDestroy(void *ctx)
{
  PetscFunctionBegin;
  PetscCall(PetscFree(ctx));
  PetscFunctionReturn(0);
}

static PetscErrorCode PulseCreate(PIC pic)
{
  PetscReal *amp;

  PetscFunctionBegin;
  PetscCall(PetscNew(&amp));
  *amp = 0.05;
  PetscCall(PICSetDomain(pic, 0.0, 1.0));
  PetscCall(PICSetFinalTime(pic, 0.1));
  PetscCall(PICSetGamma(pic, 1.4));
  PetscCall(PICSetCells(pic, 100));
  PetscCall(PICSetViscosity(pic, 0.0, 0.0));
  PetscCall(PICSetBoundary(pic, PIC_BC_PERIODIC, PIC_BC_PERIODIC));
  PetscCall(PICSceneSetInitial(pic, PulseInitial, amp));
  PetscCall(PICSceneSetSetFromOptions(pic, PulseOptions, amp));
  PetscCall(PICSceneSetDestroy(pic, PulseDestroy));
  PetscFunctionReturn(0);
}

int main(int argc, char **argv)
{
  PIC pic;

  PetscCall(PetscInitialize(&argc, &argv, NULL, "picgas test: a scene registered by the host program\n"));
  PetscCall(PICSceneRegister("pulse", PulseCreate));
  PetscCall(PICCreate(PETSC_COMM_WORLD, &pic));
  PetscCall(PICSetFromOptions(pic));
  PetscCall(PICSolve(pic));
  PetscCall(PICPrintSummary(pic, NULL));
  PetscCall(PICDestroy(&pic));
  PetscCall(PetscFinalize());
  return 0;
}
