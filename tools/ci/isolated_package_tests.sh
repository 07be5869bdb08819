#!/usr/bin/env bash
# Every published package is built as a wheel (uv build --all-packages) and checked (twine check);
# then each, installed from the wheels with only its declared dependencies, the workspace packages it
# needs and its `test` extra, into a fresh venv outside the workspace, runs its own fast tests (its
# README's command, without the slow marker). The matrix is derived from the workspace (tools/ci/package_matrix.py).
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

cd "$root"
uv build -q --all-packages -o "$work/dist"
uv run --frozen twine check --strict "$work"/dist/*.whl

mapfile -t matrix < <(uv run --frozen python tools/ci/package_matrix.py --wheels "$work/dist")
[ "${#matrix[@]}" -gt 0 ] || { echo "empty package matrix (tools/ci/package_matrix.py failed)" >&2; exit 1; }

for row in "${matrix[@]}"; do
  IFS='|' read -r pkg wheels <<<"$row"
  name="$(basename "$pkg")"
  venv="$work/venv-$name"
  echo "== $pkg: installed alone from its wheel, its own tests"
  uv venv -q --python 3.11 "$venv" 2>/dev/null || uv venv -q "$venv"
  # shellcheck disable=SC2086
  VIRTUAL_ENV="$venv" uv pip install -q --python "$venv/bin/python" $wheels
  # the fast tests: they check what the install changes (declared dependencies, entry points, package
  # data); the slow scenarios ran above on the same code in the workspace, and running them twice
  # doubled the CI's time
  "$venv/bin/python" -m pytest -q -p no:cacheprovider -m "not slow" "$pkg/tests"
done
