#!/usr/bin/env bash
# Runs every libFuzzer harness (tests/fuzz) for SECONDS each (default 20) under ASan + UBSan:
# first its regression inputs (tests/fuzz/regressions/NAME/), then fuzzing from a copy of its
# seed corpus (tests/fuzz/corpus/NAME/) in a temporary folder, so the repository's corpus is
# never written. Builds build-fuzz (clang, -DBRICKCAST_FUZZ=ON -DBRICKCAST_SANITIZE=ON) first.
#   tools/fuzz.sh [SECONDS] [HARNESS...]     e.g. tools/fuzz.sh 60 scene protocol
# Exits non-zero when any input crashes, hangs or allocates past the limits, after naming the
# reproducer. Inputs under regressions/NAME/pending/ reproduce bugs not fixed yet: they are run
# and reported, but do not fail the run (move one up a level once its fix lands).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
seconds=${1:-20}
shift || true
build_dir=${FUZZ_BUILD_DIR:-$here/build-fuzz}
all=(protocol survey_result scene range_cache volume_header page_message zarr_metadata)
if [ $# -gt 0 ]; then harnesses=("$@"); else harnesses=("${all[@]}"); fi

# Configured every time (a no-op when nothing changed), so a folder made before the suites moved
# in here gets -DBRICKCAST_SANITIZE=ON too. -O1: less compile time on two cores.
CC=clang CXX=clang++ cmake -S "$here" -B "$build_dir" -G Ninja -DBRICKCAST_FUZZ=ON -DBRICKCAST_SANITIZE=ON \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g" >/dev/null
targets=()
for h in "${harnesses[@]}"; do targets+=("fuzz_$h"); done
cmake --build "$build_dir" -j"${JOBS:-2}" --target "${targets[@]}"

work=$(mktemp -d "${TMPDIR:-/tmp}/brickcast-fuzz.XXXXXX")
trap 'rm -rf "$work"' EXIT
# The harnesses' scratch files (scene, volume and cache files they write per input): in memory
# where there is /dev/shm, 2-3x faster (the range cache is written with fsync).
scratch=/dev/shm
[ -d "$scratch" ] && [ -w "$scratch" ] || scratch=$work
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
limits=(-rss_limit_mb=2048 -timeout=10)
# FUZZ_SEED fixes the mutation sequence (CI sets it, so a run there explores the same inputs
# each time and a crash it finds is found again); unset, each run explores anew.
if [ -n "${FUZZ_SEED:-}" ]; then limits+=(-seed="$FUZZ_SEED"); fi
failed=()
summary=()
for h in "${harnesses[@]}"; do
  bin="$build_dir/tests/fuzz/fuzz_$h"
  log="$work/$h.log"
  regressions="$here/tests/fuzz/regressions/$h"
  # Regression inputs first: each must now pass.
  files=()
  [ -d "$regressions" ] && mapfile -t files < <(find "$regressions" -maxdepth 1 -type f | sort)
  if [ ${#files[@]} -gt 0 ]; then
    echo "fuzz: $h: ${#files[@]} regression input(s)"
    if ! TMPDIR=$scratch "$bin" "${limits[@]}" "${files[@]}" > "$log" 2>&1; then
      tail -n 60 "$log"
      echo "fuzz: $h: a regression input fails again (one of ${files[*]})"
      failed+=("$h")
      summary+=("fuzz: $h: FAILED on a regression input")
      continue
    fi
  fi
  if [ -d "$regressions/pending" ]; then
    for f in "$regressions"/pending/*; do
      [ -f "$f" ] || continue
      if TMPDIR=$scratch "$bin" "${limits[@]}" "$f" > "$log" 2>&1; then
        echo "fuzz: $h: pending ${f#$here/} passes now: move it to ${regressions#$here/}/"
      else
        echo "fuzz: $h: pending ${f#$here/} still fails (a known bug, not fixed yet)"
      fi
    done
  fi
  corpus="$work/corpus/$h"
  artifacts="$work/artifacts/$h"
  mkdir -p "$corpus" "$artifacts"
  cp -r "$here/tests/fuzz/corpus/$h/." "$corpus/"
  [ ${#files[@]} -eq 0 ] || cp "${files[@]}" "$corpus/"  # fixed bugs' inputs are good seeds too
  echo "fuzz: $h for $seconds s"
  rc=0
  TMPDIR=$scratch "$bin" "${limits[@]}" -max_total_time="$seconds" -print_final_stats=1 -artifact_prefix="$artifacts/" \
    "$corpus" > "$log" 2>&1 || rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -n 1)
  if [ $rc -ne 0 ]; then
    tail -n 80 "$log"
    keep="$here/out/fuzz-artifacts/$h"
    mkdir -p "$keep"
    cp "$artifacts"/* "$keep/" 2>/dev/null || true
    echo "fuzz: $h: FOUND A BUG (exit $rc); reproducer(s): $(ls "$keep" | sed "s#^#$keep/#" | tr '\n' ' ')"
    echo "fuzz: reproduce with: $bin ${limits[*]} $keep/<file>"
    failed+=("$h")
    summary+=("fuzz: $h: FAILED after ${execs:-?} executions")
  else
    summary+=("fuzz: $h: ${execs:-?} executions in $seconds s (${rate:-?}/s), no crash")
  fi
done
printf '%s\n' "${summary[@]}"
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: failed: ${failed[*]}"
  exit 1
fi
