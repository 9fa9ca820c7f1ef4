/*
   myindividual: the built-in individual scheme (particle densities, the cell pressure from the
   particles' with the rules -pic_density_update, -pic_pressure_average, -pic_energy_exchange),
   rebuilt out of the tree from the pieces of the installed
   implementation header <picgas/private/picimpl.h>: its data with PICParticleMethodCreate(),
   each operation of pic->scheme.ops a routine of its own that calls the pieces. It does not
   call PICSchemeSetParticleMethod() nor a built-in scheme's create routine or operations, and
   gives the built-in's results bit for bit (tests/test_plugin_scheme.py).
*/
#include "plugin.h"

/* before the grid: the individual scheme's rules fit together, the particles fit in memory */
static PetscErrorCode MyCheck(PIC pic)
{
  PetscFunctionBegin;
  PetscCall(PICParticleRulesCheck(pic));
  PetscCall(PICCheckMemory(pic, PICGetParticleMethod(pic)->nfields));
  PetscFunctionReturn(0);
}

/* after the grid: the per-step buffers, the scene's particles, their deposit, the cell state
   (and with it the CFL bound pic->dtcfl) */
static PetscErrorCode MySetUp(PIC pic)
{
  PetscFunctionBegin;
  PetscCall(PICParticleMethodBuffers(pic));
  PetscCall(PICParticlesCreate(pic));
  PetscCall(PICParticlesDeposit(pic));
  PetscCall(PICStateFromAccumulators(pic));
  PetscFunctionReturn(0);
}

/* a successful trystep (PICEulerStage()) completed: the particle pass, which deposits the moved
   particles, the sum of the deposits over the ranks, the new cell state */
static PetscErrorCode MyFinish(PIC pic, PetscReal tau)
{
  PetscFunctionBegin;
  PetscCall(PICParticleStage(pic, tau));
  PetscCall(PICParticlesReduce(pic));
  PetscCall(PICStateFromAccumulators(pic));
  PetscFunctionReturn(0);
}

/* after a step: the adaptive grid and resampling, the load balance (each at its interval) */
static PetscErrorCode MyPostStep(PIC pic, PetscInt step)
{
  PetscFunctionBegin;
  PetscCall(PICGridAdaptStep(pic, step));
  PetscCall(PICBalanceStep(pic, step));
  PetscFunctionReturn(0);
}

PetscErrorCode MyParticleSchemeSetOperations(PIC pic)
{
  PICSchemeOps *ops = &pic->scheme.ops;

  PetscFunctionBegin;
  ops->check             = MyCheck;
  ops->setup             = MySetUp;
  ops->view              = PICParticlesView;
  ops->outputsize        = PICParticlesOutputSize;
  ops->viewhdf5          = PICParticlesViewHDF5;
  ops->trystep           = PICEulerStage;
  ops->finish            = MyFinish;
  ops->poststep          = MyPostStep;
  ops->totals            = PICParticlesTotals;
  ops->volumes           = PICParticlesVolumes; /* the particle volumes' consistency */
  ops->checkpointprepare = PICParticlesCheckpointPrepare;
  ops->checkpointwrite   = PICParticlesCheckpointWrite;
  ops->checkpointrelease = PICParticlesCheckpointRelease;
  ops->checkpointcheck   = PICParticlesCheckpointCheck; /* a restart checks its datasets as the built-in's */
  ops->checkpointload    = PICParticlesCheckpointLoad;
  ops->destroy           = PICParticleMethodDestroy;
  PetscFunctionReturn(0);
}

PetscErrorCode SchemeCreate_MyIndividual(PIC pic)
{
  PetscFunctionBegin;
  PetscCall(PICParticleMethodCreate(pic, PETSC_TRUE, sizeof(PICParticleMethod)));
  PetscCall(MyParticleSchemeSetOperations(pic));
  PetscFunctionReturn(0);
}
