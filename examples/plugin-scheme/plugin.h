/* The schemes of this example (myindividual.c, flip.c) and what flip.c takes from myindividual.c */
#pragma once
#include <picgas/private/picimpl.h>

/* create routines, registered by host.c with PICSchemeRegister() */
PetscErrorCode SchemeCreate_MyIndividual(PIC);
PetscErrorCode SchemeCreate_Flip(PIC);

/* every operation of a particle scheme, from the installed header's pieces (myindividual.c) */
PetscErrorCode MyParticleSchemeSetOperations(PIC);
