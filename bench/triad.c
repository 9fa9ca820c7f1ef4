/*
   picgas-triad: a STREAM-like triad, a[i] = b[i] + s*c[i], in plain C (no PETSc, no MPI).

   Usage: picgas-triad [--sync-start EPOCH] [--duration SEC] BYTES [REPEATS]

   BYTES is the total size of the three double arrays (each BYTES/24 elements; a suffix
   k, M, G means 10^3, 10^6, 10^9 and Ki, Mi, Gi means 2^10, 2^20, 2^30). The arrays are
   initialised by the process that uses them (first touch), the triad is run REPEATS times
   (default: as many as fit in about 0.5 s) and every repetition is timed on its own with
   clock_gettime(CLOCK_MONOTONIC). The one line on stdout is

       triad: bytes=<total> GB/s=<best>

   where <total> = 3 * n * 8 is the size actually used and <best> the bandwidth of the fastest
   repetition in 10^9 bytes per second. As in STREAM, a repetition is counted as moving
   24 bytes per element (read b, read c, write a); the write-allocate read of a that a
   write-back cache does as well is NOT counted, so the traffic on the memory bus is up to
   4/3 of the figure.

   Several processes at once (for example `mpirun -n 2 picgas-triad ...`, one per core): give
   them all the same --sync-start EPOCH, a CLOCK_REALTIME time in seconds that lies after their
   start-up. Each process then initialises its arrays, waits until EPOCH, runs repetitions
   until EPOCH + SEC (--duration, default 1) and reports the best of the repetitions that lay
   entirely inside that window, so that every counted repetition ran while all the others
   were running too (no flattering tail when one process finishes before the other). REPEATS
   is then ignored. The sum of the processes' figures is the aggregate bandwidth. A process
   that was not ready at EPOCH says so on stderr and exits with status 3.

   Exit status: 0 success, 1 bad arguments or allocation failure, 2 wrong result, 3 late for
   --sync-start.
*/
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define ALIGNMENT      64 /* cache line; also enough for AVX-512 loads */
#define TARGET_SECONDS 0.5
#define MAX_REPEATS    100000000L

/* Tell the compiler that memory reachable from p may have been read and changed. With this
   after every repetition it can neither drop repetitions as redundant (each computes the same
   a from the same b and c) nor the stores to a, which are otherwise never read. */
#if defined(__GNUC__) || defined(__clang__)
static inline void clobber(void *p)
{
  __asm__ __volatile__(""
                       :
                       : "r"(p)
                       : "memory");
}
#else
static void *volatile sink;
static void clobber(void *p)
{
  sink = p;
}
#endif

/* noinline keeps the kernel one clean, vectorised loop whatever the caller looks like */
#if defined(__GNUC__) || defined(__clang__)
__attribute__((noinline))
#endif
static void
triad(size_t n, double *restrict a, const double *restrict b, const double *restrict c, double s)
{
  for (size_t i = 0; i < n; i++) a[i] = b[i] + s * c[i];
}

static double now_mono(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double now_real(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void usage(FILE *f)
{
  fprintf(f, "usage: picgas-triad [--sync-start EPOCH] [--duration SEC] BYTES [REPEATS]\n"
             "  BYTES    total size of the three double arrays (suffix k,M,G = 10^3,10^6,10^9; Ki,Mi,Gi = 2^10,2^20,2^30)\n"
             "  REPEATS  number of timed repetitions (default: about %.1f s worth)\n"
             "  prints: triad: bytes=<total> GB/s=<best>\n",
          TARGET_SECONDS);
}

/* Parse a positive size with an optional decimal or binary suffix; 0 on error */
static uint64_t parse_bytes(const char *s)
{
  char  *end;
  double v, mult = 1.0;
  errno = 0;
  v     = strtod(s, &end);
  if (errno || end == s || !(v > 0)) return 0;
  if (!strcmp(end, "") || !strcmp(end, "B")) mult = 1.0;
  else if (!strcmp(end, "k") || !strcmp(end, "K") || !strcmp(end, "kB") || !strcmp(end, "KB")) mult = 1e3;
  else if (!strcmp(end, "M") || !strcmp(end, "MB")) mult = 1e6;
  else if (!strcmp(end, "G") || !strcmp(end, "GB")) mult = 1e9;
  else if (!strcmp(end, "Ki") || !strcmp(end, "KiB")) mult = 1024.0;
  else if (!strcmp(end, "Mi") || !strcmp(end, "MiB")) mult = 1024.0 * 1024.0;
  else if (!strcmp(end, "Gi") || !strcmp(end, "GiB")) mult = 1024.0 * 1024.0 * 1024.0;
  else return 0;
  v *= mult;
  if (v > 1e15) return 0;
  return (uint64_t)v;
}

static double *alloc_doubles(size_t n)
{
  void *p = NULL;
  if (posix_memalign(&p, ALIGNMENT, n * sizeof(double))) return NULL;
  return (double *)p;
}

int main(int argc, char **argv)
{
  double      sync_start = 0.0, duration = 1.0;
  int         synced = 0;
  const char *pos[2];
  int         npos = 0;

  for (int i = 1; i < argc; i++) {
    if (!strcmp(argv[i], "-h") || !strcmp(argv[i], "--help")) {
      usage(stdout);
      return 0;
    } else if (!strcmp(argv[i], "--sync-start") && i + 1 < argc) {
      char *end;
      sync_start = strtod(argv[++i], &end);
      if (*end || !(sync_start > 0)) {
        fprintf(stderr, "picgas-triad: error: bad --sync-start '%s'\n", argv[i]);
        return 1;
      }
      synced = 1;
    } else if (!strcmp(argv[i], "--duration") && i + 1 < argc) {
      char *end;
      duration = strtod(argv[++i], &end);
      if (*end || !(duration > 0)) {
        fprintf(stderr, "picgas-triad: error: bad --duration '%s'\n", argv[i]);
        return 1;
      }
    } else if (argv[i][0] == '-' && argv[i][1] == '-') {
      fprintf(stderr, "picgas-triad: error: unknown option '%s'\n", argv[i]);
      usage(stderr);
      return 1;
    } else if (npos < 2) {
      pos[npos++] = argv[i];
    } else {
      usage(stderr);
      return 1;
    }
  }
  if (npos < 1) {
    usage(stderr);
    return 1;
  }

  uint64_t bytes = parse_bytes(pos[0]);
  size_t   n     = (size_t)(bytes / (3 * sizeof(double)));
  if (n < 1) {
    fprintf(stderr, "picgas-triad: error: bad BYTES '%s' (need at least 24)\n", pos[0]);
    return 1;
  }
  long repeats = 0; /* 0: calibrate */
  if (npos == 2) {
    char *end;
    errno   = 0;
    repeats = strtol(pos[1], &end, 10);
    if (errno || *end || repeats < 1) {
      fprintf(stderr, "picgas-triad: error: bad REPEATS '%s'\n", pos[1]);
      return 1;
    }
  }

  double *a = alloc_doubles(n), *b = alloc_doubles(n), *c = alloc_doubles(n);
  if (!a || !b || !c) {
    fprintf(stderr, "picgas-triad: error: cannot allocate 3 x %zu doubles\n", n);
    return 1;
  }
  /* First touch: the pages land on this process's NUMA node. */
  for (size_t i = 0; i < n; i++) {
    a[i] = 0.0;
    b[i] = 1.0 + (double)(i & 1023) * 0x1p-10; /* exact in binary */
    c[i] = 2.0;
  }
  clobber(a);
  clobber(b);
  clobber(c);

  /* The scalar comes through a volatile so it is not a compile-time constant. */
  volatile double vs = 3.0;
  const double    s  = vs;

  /* Warm-up (page faults of a, caches, clock) and calibration. */
  double t0 = now_mono();
  triad(n, a, b, c, s);
  clobber(a);
  double t1 = now_mono(), tone = t1 - t0;
  long   warm = 1;
  while (t1 - t0 < 0.02 && warm < 1000000) { /* at least 20 ms of warm-up */
    triad(n, a, b, c, s);
    clobber(a);
    warm++;
    t1 = now_mono();
  }
  tone = (t1 - t0) / (double)warm;
  if (!repeats) {
    double r = TARGET_SECONDS / (tone > 1e-9 ? tone : 1e-9);
    repeats  = r < 10 ? 10 : (r > MAX_REPEATS ? MAX_REPEATS : (long)r);
  }

  double best = 1e300;
  long   done = 0;
  if (synced) {
    double wait = sync_start - now_real();
    if (wait < 0) {
      fprintf(stderr, "picgas-triad: error: late for --sync-start by %.3f s (start-up too slow)\n", -wait);
      return 3;
    }
    while (wait > 0.002) { /* sleep most of the wait, then spin */
      struct timespec ts;
      double          d = wait - 0.001;
      ts.tv_sec         = (time_t)d;
      ts.tv_nsec        = (long)((d - (double)ts.tv_sec) * 1e9);
      nanosleep(&ts, NULL);
      wait = sync_start - now_real();
    }
    while (now_real() < sync_start) {}
    /* Monotonic clock for the repetitions; the window end is mapped from the realtime clock once. */
    double end = now_mono() + (sync_start + duration - now_real());
    for (;;) {
      double ta = now_mono();
      triad(n, a, b, c, s);
      clobber(a);
      double tb = now_mono();
      if (tb > end) break; /* this one ran past the window: not counted, and stop */
      if (tb - ta < best) best = tb - ta;
      done++;
    }
    if (!done) {
      fprintf(stderr, "picgas-triad: error: no repetition fitted in the %.3f s window (one takes %.3f s)\n", duration, tone);
      return 3;
    }
  } else {
    for (long r = 0; r < repeats; r++) {
      double ta = now_mono();
      triad(n, a, b, c, s);
      clobber(a);
      double tb = now_mono();
      if (tb - ta < best) best = tb - ta;
      done++;
    }
  }

  /* Check the result, which also makes a[] live. b + 3*2 is exact in double. */
  double sum = 0.0;
  for (size_t i = 0; i < n; i++) sum += a[i];
  double expect = 0.0;
  for (size_t i = 0; i < n; i++) expect += 1.0 + (double)(i & 1023) * 0x1p-10 + 6.0;
  if (a[0] != 7.0 || a[n - 1] != b[n - 1] + 6.0 || (sum > expect ? sum - expect : expect - sum) > 1e-12 * expect) {
    fprintf(stderr, "picgas-triad: error: wrong result (checksum %.17g, expected %.17g)\n", sum, expect);
    return 2;
  }

  const double total = 3.0 * (double)n * (double)sizeof(double); /* 24 B per element, no write-allocate */
  printf("triad: bytes=%.0f GB/s=%.3f\n", total, total / best * 1e-9);
  if (getenv("PICGAS_TRIAD_VERBOSE"))
    fprintf(stderr, "picgas-triad: n=%zu repetitions=%ld best=%.3e s first=%.3e s checksum=%.17g\n", n, done, best, tone, sum);
  free(a);
  free(b);
  free(c);
  return 0;
}
