#!/usr/bin/env bash
# run-campaign.sh — a bounded libFuzzer campaign on the scenario reader.
#
#   tests/fuzz/run-campaign.sh [-t SECONDS] [-j WORKERS] [-o OUTDIR] [-c] [-- LIBFUZZER_FLAGS]
#
#   -t  wall time of the campaign in seconds (default 300)
#   -j  parallel fuzzing processes (libFuzzer fork mode; default 1)
#   -o  output folder (default build/fuzz-campaign): corpus/ (the grown
#       corpus; seeds stay untouched in tests/fuzz/corpus), crashes/ (every
#       crash, timeout and out-of-memory input), fuzz.log
#   -c  afterwards, line coverage of driver/ over the grown corpus
#       (clang source-based coverage, llvm-cov report)
#   after --, flags for libFuzzer itself, e.g. -use_value_profile=1
#
# Builds build/fuzz-libfuzzer (clang, address+undefined sanitizers, CP_FUZZ=ON)
# and prints executions, exec/s, coverage and the inputs found. Continues
# after a crash (fork mode with -ignore_crashes) so that one campaign lists
# them all. A found input belongs in tests/fuzz/regressions/ once fixed.
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$PWD
secs=300 workers=1 out=build/fuzz-campaign cov=0
while getopts "t:j:o:c" opt; do
  case $opt in
    t) secs=$OPTARG ;;
    j) workers=$OPTARG ;;
    o) out=$OPTARG ;;
    c) cov=1 ;;
    *) sed -n '2,17p' "$0"; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
command -v clang >/dev/null || { echo "clang not found (apt-get install clang)"; exit 1; }

bld=build/fuzz-libfuzzer
# the whole driver carries coverage instrumentation; only the target links
# libFuzzer's main
CC=clang cmake -S . -B "$bld" -DCMAKE_BUILD_TYPE=Asan -DCP_FUZZ=ON -DCP_NATIVE=OFF \
  -DCMAKE_C_FLAGS="-fsanitize=fuzzer-no-link" >"$bld.configure.log" 2>&1 ||
  { cat "$bld.configure.log"; exit 1; }
cmake --build "$bld" --target fuzz_scenario -j2 >"$bld.build.log" 2>&1 ||
  { cat "$bld.build.log"; exit 1; }

mkdir -p "$out/corpus" "$out/crashes"
log=$out/fuzz.log
start=$(date -u +%FT%TZ)
echo "campaign: $secs s, $workers worker(s), extra flags: ${*:-none}, started $start on $(uname -n) ($(nproc) cpus), $(clang --version | head -1)"
# -timeout 5 s: a valid scene loads in well under a millisecond, so any input
# that takes seconds is a hang. -rss_limit_mb / -malloc_limit_mb 2048: the
# reader allocates kilobytes; a request for gigabytes is a finding.
set +e
ASAN_OPTIONS=abort_on_error=1:detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
  "$bld/tests/fuzz/fuzz_scenario" "$out/corpus" tests/fuzz/corpus \
  -dict=tests/fuzz/scenario.dict -max_total_time="$secs" -timeout=5 \
  -rss_limit_mb=2048 -malloc_limit_mb=2048 -max_len=8192 \
  -fork="$workers" -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 \
  -artifact_prefix="$out/crashes/" -print_final_stats=1 "$@" >"$log" 2>&1
rc=$?
set -e

# fork mode prints one status line per job: "#EXECS: cov: C ft: F corp: N
# exec/s: E oom/timeout/crash: O/T/X time: Ts"
last=$(grep -E '^#[0-9]+: cov:' "$log" | tail -1 || true)
echo "libFuzzer exit code: $rc (log: $log)"
echo "last status: ${last:-none (see the log)}"
execs=$(sed -nE 's/^#([0-9]+): cov:.*/\1/p' <<<"$last")
echo "executions: ${execs:-?}"
echo "corpus: $(ls "$out/corpus" | wc -l) inputs"
n=$(find "$out/crashes" -type f | wc -l)
echo "findings in $out/crashes: $n"
for f in $(find "$out/crashes" -type f | sort); do
  echo "  $f ($(stat -c %s "$f") bytes)"
done
# a summary of each distinct report (sanitizer or contract) from the log
grep -E 'ERROR: (AddressSanitizer|UndefinedBehaviorSanitizer|libFuzzer)|runtime error|contract broken|SUMMARY' "$log" |
  sed -E 's/==[0-9]+==//' | sort | uniq -c | sort -rn | head -20 || true

if [ "$cov" = 1 ]; then
  cb=build/fuzz-coverage
  CC=clang cmake -S . -B "$cb" -DCMAKE_BUILD_TYPE=Debug -DCP_NATIVE=OFF \
    -DCMAKE_C_FLAGS="-fprofile-instr-generate -fcoverage-mapping" \
    -DCMAKE_EXE_LINKER_FLAGS="-fprofile-instr-generate" >"$cb.configure.log" 2>&1 ||
    { cat "$cb.configure.log"; exit 1; }
  cmake --build "$cb" --target fuzz_scenario_regressions -j2 >"$cb.build.log" 2>&1 ||
    { cat "$cb.build.log"; exit 1; }
  LLVM_PROFILE_FILE="$out/cov.profraw" "$cb/tests/fuzz/fuzz_scenario_regressions" \
    "$out/corpus" tests/fuzz/corpus tests/fuzz/regressions >/dev/null 2>&1 || true
  llvm-profdata merge -o "$out/cov.profdata" "$out/cov.profraw"
  echo "line coverage of the scenario reader (grown corpus + seeds + regressions):"
  llvm-cov report "$cb/tests/fuzz/fuzz_scenario_regressions" -instr-profile="$out/cov.profdata" \
    "$root/driver/units.c" "$root/driver/scenario_ini.c" "$root/driver/scenario.c" \
    "$root/driver/scenario_derived.c"
fi
