/*
   flip: a FLIP/PIC blend of the particle velocity update, with the energy correction that
   keeps the total energy at round-off.

   The particle method's pass sets every particle's velocity to its cell's new velocity u1_i
   (PIC: the particle forgets its own velocity, which damps the noise and dissipates). FLIP
   keeps the particle's deviation from its cell's velocity u_i at the start of the step (the
   mass average of the cell's particles):
       u_k <- u1_i + a (u_k - u_i),        a = -pic_flip_alpha in [0, 1] (0: PIC, 1: FLIP)
   The cell's momentum is unchanged (sum m (u_k - u_i) = 0), but its particles' kinetic energy
   becomes M u1^2/2 + a^2 Var_i with Var_i = sum m (u_k - u_i)^2 / 2 = (MU2 - MU^2/M)/2 of the
   deposit. The cell's internal energy e_i = (ME + MU2/2)/M - u_i^2/2 already counts Var_i (the
   kinetic energy of the spread becomes internal energy in (22)), so the particles' internal
   energies must add up to a^2 Var_i less than the method gives them: the normalisation (18)
   of the cell, e_k <- max(e_k + de, 0) a + b, is scaled by 1 - a^2 Var_i / (M e1_i). Where that
   would be negative (little internal energy, much spread) a is lowered in that cell to
   sqrt(M e1_i / Var_i): the internal energy stays >= 0 and the total energy is kept.

   The scheme is the individual one (myindividual.c's operations) with its own data (the
   particle method's first, then the blend), its option read in its setfromoptions operation
   inside the PIC's options block, and a trystep that is PICEulerStage() followed by the blend
   coefficients. The per-particle velocity is the particle pass's velocity blend
   (PICParticleMethod velocityblend and blend, a compile-time variant of the pass); a = 0 gives
   the individual scheme bit for bit.
*/
#include "plugin.h"
#include <stdlib.h>

typedef struct {
  PICParticleMethod pm;    /* first: the particle method's data, as every piece finds it */
  PetscReal         alpha; /* -pic_flip_alpha */
} Flip;

/* -pic_flip_alpha, checked as written (PETSc's reader would say neither the option nor what is
   allowed) */
static PetscErrorCode FlipSetFromOptions(PIC pic, PetscOptionItems *PetscOptionsObject)
{
  Flip       *fl   = (Flip *)pic->scheme.data;
  MPI_Comm    comm = PetscObjectComm((PetscObject)pic);
  const char *pre = PetscOptionsObject->prefix ? PetscOptionsObject->prefix : "", *raw = NULL;
  PetscBool   set;

  PetscFunctionBegin;
  PetscCall(PetscOptionsFindPair(PetscOptionsObject->options, PetscOptionsObject->prefix, "-pic_flip_alpha", &raw, &set));
  if (set) {
    char        *end = NULL;
    const double a   = raw ? strtod(raw, &end) : 0.0;
    PetscCheck(raw && raw[0], comm, PETSC_ERR_ARG_WRONG, "-%spic_flip_alpha needs a value: the FLIP/PIC blend 0 <= alpha <= 1 (0: PIC, 1: FLIP)", pre);
    PetscCheck(end != raw && !*end, comm, PETSC_ERR_ARG_WRONG, "-%spic_flip_alpha %s is not a number: the FLIP/PIC blend needs 0 <= alpha <= 1 (0: PIC, 1: FLIP)", pre, raw);
    PetscCheck(a >= 0 && a <= 1, comm, PETSC_ERR_ARG_OUTOFRANGE, "-%spic_flip_alpha %s is out of range: the FLIP/PIC blend needs 0 <= alpha <= 1 (0: PIC, 1: FLIP)", pre, raw);
  }
  PetscCall(PetscOptionsReal("-pic_flip_alpha", "FLIP/PIC blend of the particle velocity update, u_k <- u1_i + alpha (u_k - u_i): 0 PIC, 1 FLIP", "SchemeCreate_Flip", fl->alpha, &fl->alpha, NULL));
  PetscFunctionReturn(0);
}

/* After a successful Eulerian stage: each owned cell's alpha_i and u_i for the pass, and its
   normalisation (18) scaled so that the particles' internal energy is a^2 Var_i less */
static PetscErrorCode FlipBlendCoefficients(PIC pic)
{
  Flip            *fl = (Flip *)pic->scheme.data;
  PICCoef         *cf = pic->kern.coef;
  const PetscInt   xs = pic->xs, xm = pic->xm, gxs = pic->gxs;
  const PetscReal  alpha = fl->alpha;
  const PetscReal *sg, *acc;
  PetscReal       *bl;

  PetscFunctionBegin;
  if (fl->pm.nblend < 2 * pic->gxm) { /* the partition may have changed (load balance) */
    PetscCall(PetscFree(fl->pm.blend));
    fl->pm.nblend = 2 * pic->gxm;
    PetscCall(PetscMalloc1(fl->pm.nblend, &fl->pm.blend));
  }
  bl = fl->pm.blend;
  PetscCall(VecGetArrayRead(pic->state, &sg)); /* the start of the step (u_i, e_i, M_i) */
  PetscCall(VecGetArrayRead(pic->acc, &acc));  /* the deposit it came from */
  for (PetscInt i = 0; i < xm; i++) {
    const PetscInt   l = xs + i - gxs;
    const PetscReal *s = sg + i * PIC_NF, *a = acc + i * PIC_NA, M = s[PIC_F_M];
    PetscReal        al = 0, ui = 0;
    if (M > 0) {
      /* Var_i as the cell energy (22) counts it, and the cell's new internal energy M e1 */
      const PetscReal var = PetscMax(0.5 * (a[PIC_A_MU2] - a[PIC_A_MU] * s[PIC_F_U]), 0.0);
      const PetscReal Q   = M * (s[PIC_F_E] + cf[l].de);
      PetscReal       r   = 1;
      ui                  = s[PIC_F_U];
      al                  = alpha;
      if (al * al * var > Q) al = Q > 0 ? PetscSqrtReal(Q / var) : 0.0; /* keep e >= 0 */
      if (Q > 0) r = PetscMax(1.0 - al * al * var / Q, 0.0);
      /* both by the same factor: the floor pass of PICParticleStage() finishes a flagged
         cell from b (its new energy) and keeps the factor */
      cf[l].a *= r;
      cf[l].b *= r;
    }
    bl[2 * l]     = al;
    bl[2 * l + 1] = ui;
  }
  PetscCall(VecRestoreArrayRead(pic->acc, &acc));
  PetscCall(VecRestoreArrayRead(pic->state, &sg));
  PetscFunctionReturn(0);
}

static PetscErrorCode FlipTryStep(PIC pic, PetscReal tau, PetscBool *ok, PetscInt *bad)
{
  PetscFunctionBegin;
  PetscCall(PICEulerStage(pic, tau, ok, bad));
  if (*ok) PetscCall(FlipBlendCoefficients(pic));
  PetscFunctionReturn(0);
}

static PetscErrorCode FlipView(PIC pic, PetscViewer viewer)
{
  Flip *fl = (Flip *)pic->scheme.data;
  char  a[32], a2[32];

  PetscFunctionBegin;
  (void)snprintf(a, sizeof(a), "%g", (double)fl->alpha); /* as written: 1, not PETSc's "1." */
  (void)snprintf(a2, sizeof(a2), "%g", (double)(fl->alpha * fl->alpha));
  PetscCall(PICParticlesView(pic, viewer));
  PetscCall(PetscViewerASCIIPrintf(viewer, "FLIP/PIC blend: u_k <- u1_i + %s (u_k - u_i); the particles' internal energy lowered by %s Var_i per cell (total energy kept)\n", a, a2));
  PetscFunctionReturn(0);
}

PetscErrorCode SchemeCreate_Flip(PIC pic)
{
  Flip *fl;

  PetscFunctionBegin;
  PetscCall(PICParticleMethodCreate(pic, PETSC_TRUE, sizeof(Flip)));
  PetscCall(MyParticleSchemeSetOperations(pic));
  fl                             = (Flip *)pic->scheme.data;
  fl->alpha                      = 1.0;
  fl->pm.velocityblend           = PETSC_TRUE; /* the pass reads blend (also after a restart) */
  pic->scheme.ops.setfromoptions = FlipSetFromOptions;
  pic->scheme.ops.trystep        = FlipTryStep;
  pic->scheme.ops.view           = FlipView;
  PetscFunctionReturn(0);
}
