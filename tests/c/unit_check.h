/*
   The checks of the C unit tests (tests/c/unit_*.c): no framework, a failed check prints
   file:line, the expression and the values, and the program's exit status is the number of
   failed checks (capped at 1 for the shell), so that ctest sees a failure.

     CHECK(cond)                       cond must hold
     CHECK_INT(got, want)              two integers must be equal
     CHECK_REAL(got, want, rtol, atol) |got - want| <= atol + rtol |want|, and got finite
     CHECK_MSG(cond, fmt, ...)         cond must hold; on failure prints the message too

   UnitSummary(name, comm) prints "name: N checks, F failed" (summed over the ranks of comm)
   and returns the exit status (1 also when nothing was checked); call it before PetscFinalize().
*/
#ifndef PICGAS_UNIT_CHECK_H
#define PICGAS_UNIT_CHECK_H

#include <petscsys.h>
#include <stdio.h>
#include <math.h>

static long unit_checks, unit_failed;

static inline void UnitFail(const char *file, int line, const char *what)
{
  int rank = 0, init = 0;
  MPI_Initialized(&init);
  if (init) MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  unit_failed++;
  fprintf(stderr, "%s:%d: [rank %d] check failed: %s\n", file, line, rank, what);
}

#define CHECK(cond) \
  do { \
    unit_checks++; \
    if (!(cond)) UnitFail(__FILE__, __LINE__, #cond); \
  } while (0)

#define CHECK_MSG(cond, ...) \
  do { \
    unit_checks++; \
    if (!(cond)) { \
      char unit_msg_[512]; \
      snprintf(unit_msg_, sizeof(unit_msg_), __VA_ARGS__); \
      UnitFail(__FILE__, __LINE__, unit_msg_); \
    } \
  } while (0)

#define CHECK_INT(got, want) \
  do { \
    const long long unit_g_ = (long long)(got), unit_w_ = (long long)(want); \
    CHECK_MSG(unit_g_ == unit_w_, "%s = %lld, expected %s = %lld", #got, unit_g_, #want, unit_w_); \
  } while (0)

#define CHECK_REAL(got, want, rtol, atol) \
  do { \
    const double unit_g_ = (double)(got), unit_w_ = (double)(want); \
    const double unit_e_ = fabs(unit_g_ - unit_w_), unit_t_ = (double)(atol) + (double)(rtol)*fabs(unit_w_); \
    CHECK_MSG(isfinite(unit_g_) && unit_e_ <= unit_t_, "%s = %.17g, expected %s = %.17g (difference %.3g, allowed %.3g)", #got, unit_g_, #want, unit_w_, unit_e_, unit_t_); \
  } while (0)

static inline int UnitSummary(const char *name, MPI_Comm comm)
{
  long loc[2] = {unit_checks, unit_failed}, tot[2] = {unit_checks, unit_failed};
  int  rank = 0, init = 0;
  MPI_Initialized(&init);
  if (init) {
    MPI_Allreduce(loc, tot, 2, MPI_LONG, MPI_SUM, comm);
    MPI_Comm_rank(comm, &rank);
  }
  if (!rank) printf("%s: %ld checks, %ld failed\n", name, tot[0], tot[1]);
  return (tot[1] || !tot[0]) ? 1 : 0; /* a test that checked nothing fails too */
}

#endif
