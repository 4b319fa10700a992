#!/usr/bin/env bash
# Fuzzing of every parser (Testing/Fuzz/README.md): a separate clang build of
# Core and the libFuzzer targets (-fsanitize=fuzzer,address,undefined) in
# build-fuzz/ (IMU_FUZZ_BUILD_DIR), never in build/.
#
#   Scripts/fuzz.sh build                    configure (once) and build the fuzz build
#   Scripts/fuzz.sh seeds [TARGET]           (re)make the seed corpus from Data/, Testing/Data/, shared data
#   Scripts/fuzz.sh short [TARGET...]        bounded run of each target (IMU_FUZZ_SHORT_SECONDS, default 20):
#                                            fails on any crash; what the tests run (ctest -L fuzz_short)
#   Scripts/fuzz.sh run TARGET SECONDS [ARGS] one longer run (extra libFuzzer arguments after SECONDS)
#   Scripts/fuzz.sh bench [TOTAL_SECONDS]    the benchmark: TOTAL (default 3600) split over the targets,
#                                            a table of executions, exec/s, cov, ft and crashes
#   Scripts/fuzz.sh replay TARGET FILE...    run inputs once (a crash reproduces with its stack)
#   Scripts/fuzz.sh minimize TARGET CRASH    minimize a crashing input (-minimize_crash)
#   Scripts/fuzz.sh merge [TARGET...]        shrink each working corpus to the inputs that add coverage
#   Scripts/fuzz.sh list                     the targets
#
# Working corpus: build-fuzz/corpus/<target> (grows over runs); crashes and
# other artifacts: build-fuzz/artifacts/<target>/. Inputs also read at every
# run: build-fuzz/seeds/<target> (made at run time, never committed: the
# shared data's licenses), Testing/Fuzz/seeds/<target> (small seeds of the
# project's own) and Testing/Fuzz/regressions/<target> (reproducers of every
# bug found; a run fails at once when one of them crashes again).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${IMU_FUZZ_BUILD_DIR:-$here/build-fuzz}"
shared="${IMU_SHARED_DATA_DIR:-$here/../shared/data}"
targets=(bids bids_sidecar json_text calibration subject mapping xbus xbuscap trigno c3d sensorfiles)

# -max_len per target: room for deep nesting, wide tables, long streams.
max_len() {
  case "$1" in
    bids|bids_sidecar|json_text|xbuscap) echo 65536 ;;
    calibration|subject|c3d) echo 32768 ;;
    mapping) echo 4096 ;;
    *) echo 16384 ;;
  esac
}

die() { echo "[fuzz] $*" >&2; exit 1; }

known_target() {
  local t
  for t in "${targets[@]}"; do [ "$t" = "$1" ] && return 0; done
  die "unknown target '$1' (targets: ${targets[*]})"
}

need_build() {
  local t="$1"
  [ -x "$build/fuzz_$t" ] || die "no fuzz build at $build (fuzz_$t missing): run Scripts/fuzz.sh build"
}

cmd_build() {
  command -v clang++ >/dev/null || die "clang++ not found (Debian packages clang and libclang-rt-14-dev)"
  if [ ! -f "$build/build.ninja" ]; then
    local launcher=()
    command -v ccache >/dev/null && launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
    CC=clang CXX=clang++ cmake -S "$here/Testing/Fuzz" -B "$build" -G Ninja \
      -DCMAKE_BUILD_TYPE=RelWithDebInfo -DIMU_SHARED_DATA_DIR="$shared" "${launcher[@]}"
  fi
  # One job per core but at most 2: the machine is shared.
  local jobs; jobs="$(nproc)"; [ "$jobs" -gt 2 ] && jobs=2
  cmake --build "$build" -j "$jobs" --target imu_fuzz_seeds $(printf 'fuzz_%s ' "${targets[@]}") \
    $(printf 'imu_fuzz_replay_%s ' "${targets[@]}")
}

cmd_seeds() {
  [ -x "$build/imu_fuzz_seeds" ] || die "no fuzz build at $build: run Scripts/fuzz.sh build"
  local t
  for t in "${@:-${targets[@]}}"; do
    known_target "$t"
    rm -rf "$build/seeds/$t"
    "$build/imu_fuzz_seeds" "$t" "$build/seeds/$t" "$here" "$shared"
  done
}

# The input folders of a target: working corpus first (libFuzzer writes there).
corpus_args() {
  local t="$1" d
  mkdir -p "$build/corpus/$t" "$build/artifacts/$t"
  printf '%s\n' "$build/corpus/$t"
  for d in "$build/seeds/$t" "$here/Testing/Fuzz/seeds/$t" "$here/Testing/Fuzz/regressions/$t"; do
    [ -d "$d" ] && printf '%s\n' "$d"
  done
}

# Runs one target for $2 seconds; libFuzzer's output goes to $3.
# rss 2 GB per process, malloc limit 1 GB: a 64 KiB input that makes a parser
# allocate a gigabyte is a bug (an unbounded allocation), not bad luck.
fuzz_once() {
  local t="$1" seconds="$2" log="$3"; shift 3
  local -a dirs
  mapfile -t dirs < <(corpus_args "$t")
  local scratch; scratch="$(mktemp -d)"
  IMU_FUZZ_SCRATCH="$scratch" \
  ASAN_OPTIONS="${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:allocator_may_return_null=1}" \
  UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}" \
    "$build/fuzz_$t" -max_total_time="$seconds" -max_len="$(max_len "$t")" -timeout=20 \
      -rss_limit_mb=2048 -malloc_limit_mb=1024 -print_final_stats=1 -reload=0 \
      -artifact_prefix="$build/artifacts/$t/" "$@" "${dirs[@]}" >"$log" 2>&1
  local rc=$?
  rm -rf "$scratch"
  return $rc
}

# "executions exec/s cov ft new_units" from a libFuzzer log.
log_figures() {
  local log="$1"
  local execs rate cov ft units
  execs="$(grep -oE 'stat::number_of_executed_units: *[0-9]+' "$log" | tail -1 | awk '{print $2}')"
  rate="$(grep -oE 'stat::average_exec_per_sec: *[0-9]+' "$log" | tail -1 | awk '{print $2}')"
  cov="$(grep -o 'cov: [0-9]*' "$log" | tail -1 | awk '{print $2}')"
  ft="$(grep -o 'ft: [0-9]*' "$log" | tail -1 | awk '{print $2}')"
  units="$(grep -oE 'stat::new_units_added: *[0-9]+' "$log" | tail -1 | awk '{print $2}')"
  echo "${execs:-0} ${rate:-0} ${cov:-0} ${ft:-0} ${units:-0}"
}

cmd_short() {
  local seconds="${IMU_FUZZ_SHORT_SECONDS:-20}" t failed=0
  local -a list=("$@")
  [ ${#list[@]} -gt 0 ] || list=("${targets[@]}")
  for t in "${list[@]}"; do
    known_target "$t"
    need_build "$t"
    [ -d "$build/seeds/$t" ] || cmd_seeds "$t" >/dev/null
    local log="$build/artifacts/$t/short.log"
    mkdir -p "$build/artifacts/$t"
    if fuzz_once "$t" "$seconds" "$log"; then
      read -r execs rate cov ft units < <(log_figures "$log")
      echo "[fuzz] $t: ${seconds} s, $execs executions ($rate/s), cov $cov ft $ft, no crash"
    else
      failed=1
      echo "[fuzz] $t: FAILED (libFuzzer's report below; input kept in $build/artifacts/$t/)" >&2
      grep -v '^#[0-9]' "$log" | tail -60 >&2
    fi
  done
  return $failed
}

cmd_run() {
  [ $# -ge 2 ] || die "usage: Scripts/fuzz.sh run TARGET SECONDS [libFuzzer args]"
  local t="$1" seconds="$2"; shift 2
  known_target "$t"; need_build "$t"
  [ -d "$build/seeds/$t" ] || cmd_seeds "$t" >/dev/null
  local log="$build/artifacts/$t/run-$(date +%Y%m%d-%H%M%S).log"
  local rc=0
  fuzz_once "$t" "$seconds" "$log" "$@" || rc=$?
  read -r execs rate cov ft units < <(log_figures "$log")
  echo "[fuzz] $t: $execs executions ($rate/s), cov $cov ft $ft, log $log"
  [ $rc -eq 0 ] || { grep -v '^#[0-9]' "$log" | tail -60 >&2; return $rc; }
}

cmd_bench() {
  local total="${1:-3600}" t
  local per=$(( total / ${#targets[@]} ))
  [ "$per" -ge 1 ] || die "TOTAL_SECONDS too small"
  local out="$build/artifacts/bench-$(date +%Y%m%d-%H%M%S)"
  mkdir -p "$out"
  echo "[fuzz] benchmark: $total s over ${#targets[@]} targets ($per s each), logs in $out"
  echo "[fuzz] machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//'), load $(cut -d' ' -f1-3 /proc/loadavg)"
  printf '| target | seconds | executions | exec/s | cov | ft | corpus | crashes |\n|---|---|---|---|---|---|---|---|\n' > "$out/table.md"
  for t in "${targets[@]}"; do
    need_build "$t"
    [ -d "$build/seeds/$t" ] || cmd_seeds "$t" >/dev/null
    # A crash ends a libFuzzer run: count it and go on for the rest of the time.
    local left="$per" crashes=0 execs_sum=0 run=0 start cov=0 ft=0
    start="$(date +%s)"
    while [ "$left" -gt 0 ]; do
      run=$((run + 1))
      local log="$out/$t-$run.log"
      if ! fuzz_once "$t" "$left" "$log"; then
        crashes=$((crashes + 1))
        grep -E 'ERROR|PROPERTY FAILED|SUMMARY|Test unit written' "$log" | head -5 | sed "s/^/[fuzz] $t crash: /"
      fi
      read -r execs rate c f units < <(log_figures "$log")
      execs_sum=$((execs_sum + execs))
      [ "$c" -gt "$cov" ] && cov="$c"
      [ "$f" -gt "$ft" ] && ft="$f"
      left=$(( per - ($(date +%s) - start) ))
      [ "$crashes" -ge 20 ] && break
    done
    local elapsed=$(( $(date +%s) - start ))
    local corpus; corpus="$(find "$build/corpus/$t" -type f | wc -l)"
    local rate=$(( elapsed > 0 ? execs_sum / elapsed : 0 ))
    printf '| %s | %s | %s | %s | %s | %s | %s | %s |\n' "$t" "$elapsed" "$execs_sum" "$rate" "$cov" "$ft" "$corpus" "$crashes" \
      | tee -a "$out/table.md"
  done
  echo "[fuzz] table: $out/table.md"
  cat "$out/table.md"
}

cmd_replay() {
  [ $# -ge 2 ] || die "usage: Scripts/fuzz.sh replay TARGET FILE..."
  local t="$1"; shift
  known_target "$t"; need_build "$t"
  IMU_FUZZ_SCRATCH="$(mktemp -d)" "$build/fuzz_$t" -runs=1 "$@"
}

cmd_minimize() {
  [ $# -eq 2 ] || die "usage: Scripts/fuzz.sh minimize TARGET CRASH_FILE"
  local t="$1" crash="$2"
  known_target "$t"; need_build "$t"
  "$build/fuzz_$t" -minimize_crash=1 -max_total_time=120 -exact_artifact_path="$crash.min" "$crash" || true
  echo "[fuzz] minimized input: $crash.min"
}

cmd_merge() {
  local t
  for t in "${@:-${targets[@]}}"; do
    known_target "$t"; need_build "$t"
    local -a dirs
    mapfile -t dirs < <(corpus_args "$t")
    local fresh="$build/corpus/$t.merged"
    rm -rf "$fresh"; mkdir -p "$fresh"
    "$build/fuzz_$t" -merge=1 -max_len="$(max_len "$t")" "$fresh" "${dirs[@]}" >"$build/artifacts/$t/merge.log" 2>&1
    rm -rf "$build/corpus/$t"; mv "$fresh" "$build/corpus/$t"
    echo "[fuzz] $t: $(find "$build/corpus/$t" -type f | wc -l) inputs after merge"
  done
}

case "${1:-}" in
  build) shift; cmd_build "$@" ;;
  seeds) shift; cmd_seeds "$@" ;;
  short) shift; cmd_short "$@" ;;
  run) shift; cmd_run "$@" ;;
  bench) shift; cmd_bench "$@" ;;
  replay) shift; cmd_replay "$@" ;;
  minimize) shift; cmd_minimize "$@" ;;
  merge) shift; cmd_merge "$@" ;;
  list) printf '%s\n' "${targets[@]}" ;;
  *) sed -n '2,21p' "$0" | sed 's/^# \{0,1\}//'; exit 2 ;;
esac
