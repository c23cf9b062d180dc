#!/bin/sh
# Fails if any of our C and C++ sources differs from clang-format's output.
set -u
CLANG_FORMAT=${1:-clang-format}
files=$(git ls-files '*.cpp' '*.hpp' '*.c' 2>/dev/null || find common lab master slave netem tests -name '*.[ch]pp' -o -name '*.c')
# shellcheck disable=SC2086
"$CLANG_FORMAT" --dry-run --Werror $files
