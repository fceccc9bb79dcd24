#!/usr/bin/env bash
# The longest functions of bisac, from universal-ctags' function extents:
#   bash scripts/function_lengths.sh [N] [PATH...]
# prints the N longest (default 20) as `file:line name length`, longest first,
# length in lines from the opening line to the closing one. PATHs default to
# core/ montecarlo/ python/ bench/. C and C++ function definitions and Python
# functions, methods and classes are listed (a Python class is one unit, so
# its extent shows a class that has grown too big); C++ names carry their
# class (`ScaRun::Step`), Python methods theirs (`Slot.feasible`).
# PATHs are taken from the source root.
# Needs Debian's universal-ctags (apt-get install universal-ctags; scripts/setup.sh
# --tests installs it, since the docs test runs this script).
set -euo pipefail
cd "$(dirname "$0")/.."

count=20
if [[ $# -gt 0 && "$1" =~ ^[0-9]+$ ]]; then
  count="$1"
  shift
elif [[ $# -gt 0 && "$1" != */* && ! -e "$1" ]]; then
  echo "function_lengths.sh: N = '$1': must be a whole number of functions to list" >&2
  exit 2
fi
if [[ $# -eq 0 ]]; then
  set -- core montecarlo python bench
fi
if ! ctags --version 2>/dev/null | grep -q 'Universal Ctags'; then
  echo "function_lengths.sh: needs universal-ctags (apt-get install universal-ctags)" >&2
  exit 1
fi

# --excmd=number keeps each tag on one line (no source pattern with tabs);
# the fields line: and end: give the extent, class: the enclosing class.
ctags -R --sort=no --excmd=number --fields=+nesK -o - \
    --languages=C,C++,Python --kinds-C=f --kinds-C++=f --kinds-Python=fcm "$@" |
  awk -F'\t' '
    {
      name = $1; file = $2; line = ""; end = ""; scope = ""; lang = ""
      for (i = 4; i <= NF; ++i) {
        if ($i ~ /^line:/) line = substr($i, 6)
        else if ($i ~ /^end:/) end = substr($i, 5)
        else if ($i ~ /^class:/) scope = substr($i, 7)
      }
      if (line == "" || end == "" || name ~ /^__anon/) next  # lambdas: part of their function
      if (scope != "") {
        sub(/.*::/, "", scope)  # the innermost class only
        name = scope (file ~ /\.py$/ ? "." : "::") name
      }
      printf "%d\t%s:%s %s %d\n", end - line + 1, file, line, name, end - line + 1
    }' |
  sort -t$'\t' -k1,1nr -k2,2 | awk -v n="$count" 'NR <= n' | cut -f2-
# (awk, not head: head exits after N lines and sort then dies of SIGPIPE, which pipefail
# turns into the script's exit status 141.)
