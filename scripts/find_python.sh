#!/usr/bin/env bash
# Prints the path of a Python interpreter that has matplotlib. Debian's
# /usr/bin/python3 (python3-matplotlib) comes first: another python3 (pyenv,
# conda) may be first on PATH without it.
set -u
for py in /usr/bin/python3 "$(command -v python3 2>/dev/null)" /usr/local/bin/python3; do
  [ -n "$py" ] && [ -x "$py" ] || continue
  if "$py" -c "import matplotlib" >/dev/null 2>&1; then
    echo "$py"
    exit 0
  fi
done
echo "find_python: error: no python3 with matplotlib; run scripts/setup.sh (python3-matplotlib)" >&2
exit 1
