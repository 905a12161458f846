#!/usr/bin/env bash
# The Python package: `pip install ./python pytest meshio` in a fresh venv,
# then pytest on python/tests. Prints "python: N passed" for the summary.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
python3 -m venv "$work/venv"
# maturin builds in the workspace's target dir; the dev profile reuses the
# dependencies the Rust tests just compiled (they are optimised there too).
MATURIN_PEP517_ARGS="--profile dev" "$work/venv/bin/pip" install --quiet \
  --disable-pip-version-check ./python pytest meshio

# The CLI the tests compare against: the dev build `cargo test` made (a
# build of it alone would resolve other features and compile it again).
if [ ! -x target/debug/halfmesh-deform ]; then
  cargo build --quiet -p halfmesh-deform --bin halfmesh-deform
fi
log="$work/pytest.log"
set +e
HALFMESH_DEFORM="$root/target/debug/halfmesh-deform" \
  "$work/venv/bin/python" -m pytest python/tests -q -p no:cacheprovider 2>&1 | tee "$log"
rc=${PIPESTATUS[0]}
set -e
# Exit 5 (nothing collected) fails like any other non-zero exit.
if [ "$rc" -ne 0 ]; then
  echo "pytest exited $rc" >&2
  exit 1
fi
passed="$(grep -Eo '[0-9]+ passed' "$log" | tail -1 | grep -Eo '[0-9]+')"
echo "python: $passed passed"
