#!/usr/bin/env bash
# Each published package, built as a wheel and installed with only its declared dependencies
# (plus its own test dependencies) into a fresh venv outside the workspace, runs its own tests.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# package dir | local packages it needs installed (itself first) | test-only requirements from PyPI,
# derived from the workspace members' pyproject files (tools/ci/package_matrix.py)
mapfile -t matrix < <(cd "$root" && uv run --frozen python tools/ci/package_matrix.py)
[ "${#matrix[@]}" -gt 0 ] || { echo "empty package matrix (tools/ci/package_matrix.py failed)" >&2; exit 1; }

for row in "${matrix[@]}"; do
  IFS='|' read -r pkg locals extras <<<"$row"
  name="$(basename "$pkg")"
  venv="$work/$name"
  echo "== $pkg: isolated install and tests"
  uv venv -q --python 3.11 "$venv" 2>/dev/null || uv venv -q "$venv"
  args=()
  for l in $locals; do args+=("$root/$l"); done
  # shellcheck disable=SC2086
  VIRTUAL_ENV="$venv" uv pip install -q --python "$venv/bin/python" "${args[@]}" $extras
  (cd "$root" && "$venv/bin/python" -m pytest -q -p no:cacheprovider "$pkg/tests")
done
