#!/usr/bin/env bash
# The format check: the C sources (src/, include/, tests/c/, examples/) against the repository's
# .clang-format (PETSc's style, adapted to this code: see the comments in .clang-format).
#
#   bash scripts/check-format.sh         lists the files clang-format would change and how many
#                                        lines; exit status 1 if there are any, 0 if none
#   bash scripts/check-format.sh --fix   reformats those files in place
#
# Environment: CLANG_FORMAT (default clang-format). The style is checked with clang-format 14
# (Debian 12's); other versions may format some constructs differently.
set -euo pipefail

usage() {
  cat <<EOF
usage: bash scripts/check-format.sh [--fix]

  (no argument)  list the C files under src/ include/ tests/c/ examples/ that differ from
                 the .clang-format style; exit status 1 if any does
  --fix          reformat them in place
EOF
}

fix=0
case "${1:-}" in
  "") ;;
  --fix) fix=1 ;;
  -h | --help)
    usage
    exit 0
    ;;
  *)
    echo "check-format: unknown argument '$1'" >&2
    usage >&2
    exit 2
    ;;
esac
[[ $# -le 1 ]] || {
  usage >&2
  exit 2
}

cd "$(dirname "${BASH_SOURCE[0]}")/.."
CF=${CLANG_FORMAT:-clang-format}
if ! command -v "$CF" >/dev/null 2>&1; then
  echo "check-format: error: '$CF' not found: install it (Debian: apt-get install clang-format) or set CLANG_FORMAT" >&2
  exit 2
fi
[[ -r .clang-format ]] || {
  echo "check-format: error: no .clang-format in $(pwd)" >&2
  exit 2
}
version=$("$CF" --version | sed -n 's/.*version \([0-9][0-9]*\)\..*/\1/p')
if [[ "$version" != 14 ]]; then
  echo "check-format: warning: $("$CF" --version) is not clang-format 14, which the style is checked with; some lines may differ" >&2
fi

mapfile -t files < <(find src include tests/c examples bench -type f \( -name '*.c' -o -name '*.h' \) | LC_ALL=C sort)

if [[ $fix -eq 1 ]]; then
  "$CF" -i --style=file "${files[@]}"
  echo "check-format: formatted ${#files[@]} files"
  exit 0
fi

bad=()
lines=0
for f in "${files[@]}"; do
  if ! "$CF" --dry-run --Werror --style=file "$f" >/dev/null 2>&1; then
    n=$("$CF" --style=file "$f" | diff "$f" - | grep -c '^<' || true)
    bad+=("$f")
    lines=$((lines + n))
    printf '  %s: %d lines\n' "$f" "$n"
  fi
done
if [[ ${#bad[@]} -gt 0 ]]; then
  echo "check-format: ${#bad[@]} of ${#files[@]} files differ from .clang-format ($lines lines); fix with: bash scripts/check-format.sh --fix" >&2
  exit 1
fi
echo "check-format: all ${#files[@]} files are formatted"
