#!/usr/bin/env bash
# Golden outputs: the JSON of every reproduce target, of calibrate (seed 1) and of
# model / mvs modes / prioritize, recorded with the binary of commit 7c295b4 (before the
# experiments moved from the CLI into the library). crates/flexhex-cli/tests/golden.rs re-runs
# the same commands (the list below is duplicated there) and compares every key and number.
# Monte Carlo targets run with fewer experiments so that the test stays within the CI budget.
# Usage: tests/data/golden/make.sh PATH/TO/flexhex
set -euo pipefail
bin=${1:?usage: make.sh PATH/TO/flexhex}
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d)
run() { # name, args...
  local name=$1; shift
  local t0=$(date +%s.%N)
  "$bin" "$@" > "$tmp/$name.stdout"
  echo "$name: $(echo "$(date +%s.%N) - $t0" | bc) s"
}
cd "$tmp"
run calibrate calibrate --out calibrate --json
for t in chen2002-decoupling chen2001-pointing yang2016-modes yang2016-fig8 yang2016-gains \
         yang2016-table4 chen2001-sec5-3 chen2001-ch4 isolation; do
  run "$t" reproduce "$t" --out "$t" --json
done
run chen2001-fig3.3 reproduce chen2001-fig3.3 --experiments 40 --out chen2001-fig3.3 --json
run chen2001-fig3.2 reproduce chen2001-fig3.2 --experiments 3 --out chen2001-fig3.2 --json
run model model --preset uw --json
run model-about model --config "$here/../../../examples/uw.toml" --about 0,0,-0.01209 --json
run mvs-modes mvs modes --json
run prioritize prioritize --model uw --single-failures --json
rm -rf "$here/out"; mkdir -p "$here/out"
for f in *.stdout; do cp "$f" "$here/out/${f%.stdout}.json"; done
find . -name '*.json' ! -name '*.stdout' | while read -r f; do
  d="$here/out/files/$(dirname "$f")"; mkdir -p "$d"; cp "$f" "$d/"
done
rm -rf "$tmp"
