#!/usr/bin/env bash
# The libFuzzer campaign CI runs after the tests: builds the fuzz targets
# (tests/fuzz) with clang, ASan, UBSan and libFuzzer in build-fuzz, then runs
# each for FUZZ_SECONDS (default 60) on a copy of its seed and regression
# corpus. Fails on any crash, leak, timeout (10 s per input) or allocation
# over 2 GiB. Crashers are left in build-fuzz/artifacts/TARGET/: once fixed,
# copy them into tests/fuzz/regressions/TARGET/, which the ordinary tests
# replay (tests/test_fuzz_corpus.cpp).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${FUZZ_SECONDS:-60}
CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTRC_FUZZ=ON \
  -DTRC_TESTS=OFF > /dev/null
cmake --build build-fuzz --target fuzz_gltf fuzz_settings fuzz_cache_file
failed=0
for t in gltf settings cache_file; do
  work=build-fuzz/corpus/$t
  art=build-fuzz/artifacts/$t
  rm -rf "$work" "$art"
  mkdir -p "$work" "$art"
  cp tests/fuzz/corpus/$t/* tests/fuzz/regressions/$t/* "$work"/
  log=build-fuzz/fuzz_$t.log
  rc=0
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:allocator_may_return_null=0 \
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "build-fuzz/tests/fuzz/fuzz_$t" "$work" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=4096 \
    -malloc_limit_mb=2048 -max_len=65536 -artifact_prefix="$art/" -print_final_stats=1 > "$log" 2>&1 || rc=$?
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  corpus=$(ls "$work" | wc -l)
  if [ "$rc" -ne 0 ]; then
    echo "fuzz_$t: FAILED (exit $rc) after $runs inputs; crasher in $art, log $log"
    grep -E "ERROR|SUMMARY|==[0-9]+==" "$log" | head -20 || true
    failed=1
  else
    echo "fuzz_$t: $runs inputs in ${seconds} s, no crash, leak or timeout (corpus now $corpus files)"
  fi
done
exit $failed
