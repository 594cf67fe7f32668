#!/usr/bin/env bash
# The second test command (README, docs/stability.md): the whole suite under
# AddressSanitizer + UndefinedBehaviorSanitizer, built with clang in
# build-asan/ (RelWithDebInfo), plus the libFuzzer target fuzz/fuzz_load_bake
# run over a fixed number of inputs as one more CTest test. Any sanitizer
# report fails the test it happens in (UBSan does not recover; a report also
# breaks the CLI tests' one-line stderr checks).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="$root/build-asan"
"$root/tools/install-deps.sh" --fuzz

# ASan (with LeakSanitizer: leaks fail a test too): exitcode=86 so that a
#   finding never looks like one of aobox's documented exit codes (1-4) to
#   the CLI tests; stack-use-after-return and init-order checks on.
# UBSan: print the stack and stop at the first report.
export ASAN_OPTIONS="${ASAN_OPTIONS:-exitcode=86:detect_stack_use_after_return=1:check_initialization_order=1:strict_string_checks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

mkdir -p "$build"
log="$build/build.log"
# Without MPI: Open MPI's MPI_Init and MPI_Finalize leak in libmpi and in the
# components it loads and unloads (LeakSanitizer reports with no aobox frame,
# many in <unknown module>), so every mpirun test would fail here. The MPI
# tests skip with a message in this build and run in the main suite; the
# shard and merge tests, which need no MPI, run here too.
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DAOBOX_SANITIZE=ON -DAOBOX_FUZZ=ON -DAOBOX_BUILD_BENCHMARKS=OFF -DAOBOX_MPI=OFF "$@" > "$log" 2>&1 || { cat "$log"; exit 1; }
cmake --build "$build" -j"$(nproc)" >> "$log" 2>&1 || { tail -50 "$log"; exit 1; }
ctest --test-dir "$build" --output-on-failure -j"$(nproc)" --timeout 3600
