#!/usr/bin/env bash
# Each published package, built as a wheel and installed with only its declared dependencies
# (plus its own test dependencies) into a fresh venv outside the workspace, runs its own tests.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# package dir | local packages it needs installed (itself first) | test-only extras from PyPI
matrix=(
  "packages/gaitstack|packages/gaitstack|pytest hypothesis"
  "robots|robots packages/gaitstack|pytest hypothesis"
  "packages/testing|packages/testing packages/gaitstack robots|pytest"
  "packages/mpc|packages/mpc packages/gaitstack robots|pytest"
  "packages/planner-rrt|packages/planner-rrt packages/gaitstack robots packages/mpc|pytest hypothesis"
  "packages/retarget|packages/retarget packages/gaitstack robots|pytest"
  "packages/rewards|packages/rewards packages/gaitstack|pytest"
  "packages/reward-machines|packages/reward-machines packages/gaitstack|pytest"
  "packages/evo|packages/evo packages/gaitstack packages/rewards robots|pytest"
  "packages/primitives|packages/primitives packages/gaitstack packages/rewards packages/reward-machines robots|pytest"
)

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
