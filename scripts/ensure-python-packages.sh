#!/usr/bin/env bash
# Installs the Python packages of a requirements file if any is missing
# (the third-party readers the end-to-end tests check our files with).
# As root (or inside a virtualenv) it runs pip; otherwise it prints the command.
set -euo pipefail
# Usage: ensure-python-packages.sh REQUIREMENTS [MODULES] (MODULES: the
# import names to check, space separated; default the interop readers).
req="$1"
modules="${2:-pandas pyarrow duckdb mcap}"
if python3 -c "import ${modules// /, }" 2>/dev/null; then
  exit 0
fi
if [ "$(id -u)" -ne 0 ] && [ -z "${VIRTUAL_ENV:-}" ]; then
  echo "the Python packages in $req are missing" >&2
  echo "Run:  python3 -m pip install --user -r $req" >&2
  exit 1
fi
if ! python3 -m pip --version >/dev/null 2>&1; then
  scripts/ensure-system-packages.sh python3-pip
fi
echo "installing Python packages from $req" >&2
pip=(python3 -m pip install -q --disable-pip-version-check -r "$req")
# Debian's own python refuses system-wide installs (PEP 668) unless told.
"${pip[@]}" 2>/dev/null || "${pip[@]}" --break-system-packages
