#!/bin/sh
# A speed claim is a ratio measured in one run: this alternates builds on the same machine,
# ROUNDS rounds (default 7), and prints each run's particle-steps/s (bench.py's "strong" line).
#   sh bench/alternate.sh BUILD_A BUILD_B [...]        e.g. a worktree of the baseline commit's build
# Compare the best and the median of each build; on a noisy VM repeat, and count instructions
# (valgrind --tool=callgrind) for a change that should not alter the work.
cd "$(dirname "$0")/.." || exit 1
CASE=${CASE:-400x3200:300}
for i in $(seq 1 "${ROUNDS:-7}"); do
  for b in "$@"; do
    r=$(/usr/bin/python3 bench/bench.py --build "$b" --cases "$CASE" --ranks 1 --triad-seconds 0.2 2>&1 | awk '$1=="strong"{print $8; exit}')
    echo "$b $r"
  done
done
