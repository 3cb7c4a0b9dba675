#!/usr/bin/env bash
# cargo-fuzz smoke run (issue 13): every target for SECS seconds (default 10) on a scratch
# copy of its seed corpus; prints the executions each reached; fails on a crash (the input
# is kept in fuzz/artifacts/TARGET/). Usage: fuzz/smoke.sh [SECS]
set -euo pipefail
cd "$(dirname "$0")"
secs=${1:-10}
command -v cargo-fuzz >/dev/null 2>&1 || cargo install cargo-fuzz --locked
declare -A corpus=([config_toml]=config [dataset_csv]=csv [excitation_csv]=excitation
  [dataset_npy]=npy [lti_json]=lti_json [control_design]=design)
status=0
for t in config_toml dataset_csv excitation_csv dataset_npy lti_json control_design; do
  work=$(mktemp -d)
  cp -r "corpus/${corpus[$t]}/." "$work/"
  if RUSTC_BOOTSTRAP=1 cargo fuzz run -s none "$t" "$work" -- -max_total_time="$secs" \
    -timeout=20 -rss_limit_mb=4096 -max_len=65536 >"$work.log" 2>&1; then
    echo "fuzz $t: $(grep -Eo 'Done [0-9]+ runs in [0-9]+ second' "$work.log" | tail -1)"
  else
    echo "fuzz $t: FAILED (log $work.log)"; grep -E 'panicked|SUMMARY|crash-' "$work.log" || true
    status=1
  fi
done
exit $status
