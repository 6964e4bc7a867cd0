#!/bin/sh
# Bounded libFuzzer run of the LCM reader from ctest: FUZZER WORK_DIR SEED_DIR RUNS
# A fresh work corpus each time (libFuzzer adds the inputs it finds to the first directory);
# fixed seed so a CI run is reproducible. Exits non-zero on any crash or sanitizer report.
set -eu
fuzzer=$1 work=$2 seeds=$3 runs=$4
rm -rf "$work"
mkdir -p "$work"
exec "$fuzzer" -seed=1 -runs="$runs" -max_len=4096 -max_total_time=30 -rss_limit_mb=2048 \
  -print_final_stats=1 "$work" "$seeds"
