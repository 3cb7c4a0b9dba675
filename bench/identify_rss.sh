#!/usr/bin/env bash
# Peak resident memory of `flexhex identify` on a 10^7-sample CSV (issue 3: < 50 MB).
# Generates the file (about 1.2 GB; not committed) in a temp dir, measures with
# /usr/bin/time -v, deletes it. Usage: bench/identify_rss.sh [SAMPLES]
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
N=${1:-10000000}
TARGET=${CARGO_TARGET_DIR:-$ROOT/target}
cargo build --release -p flexhex-cli --manifest-path "$ROOT/Cargo.toml" >/dev/null 2>&1
DIR=$(mktemp -d)
trap 'rm -rf "$DIR"' EXIT
# awk: deterministic pseudo-random accelerations, fb = Mp acc (UW Mp, Chen 2001 Sec. 3.4)
awk -v n="$N" 'BEGIN {
  srand(1);
  split("4.688 0.198 -0.404 1.798 -0.405 0.611 0.198 4.688 0.611 -0.405 1.798 -0.404 -0.404 0.611 4.688 0.198 -0.404 1.798 1.798 -0.405 0.198 4.688 0.611 -0.404 -0.405 1.798 -0.404 0.611 4.688 0.198 0.611 -0.404 1.798 -0.404 0.198 4.688", m, " ");
  print "# rate_hz=5000";
  print "time,fb1,fb2,fb3,fb4,fb5,fb6,acc1,acc2,acc3,acc4,acc5,acc6";
  for (k = 0; k < n; k++) {
    for (j = 1; j <= 6; j++) a[j] = rand() - 0.5;
    line = sprintf("%.10g", k / 5000.0);
    for (i = 0; i < 6; i++) { f = 0; for (j = 1; j <= 6; j++) f += m[i*6+j] * a[j]; line = line sprintf(",%.9g", f) }
    for (j = 1; j <= 6; j++) line = line sprintf(",%.9g", a[j]);
    print line;
  }
}' > "$DIR/big.csv"
ls -l "$DIR/big.csv"
/usr/bin/time -v "$TARGET/release/flexhex" identify --data "$DIR/big.csv" --json 2> "$DIR/time.txt" | head -c 400; echo
grep -E "Maximum resident|Elapsed" "$DIR/time.txt"
