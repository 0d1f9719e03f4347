#!/usr/bin/env bash
# The whole test suite once more under AddressSanitizer + UndefinedBehaviorSanitizer (docs/development.md, "CI",
# "Sanitizers"): configures and builds BUILD_DIR (default build-asan; -O1, without the bench
# program, which ctest does not run), then runs ctest with every sanitizer report fatal. The only
# suppressions are third-party ones, each documented in scripts/sanitizer.supp.
# Usage: scripts/sanitize.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-asan}
supp=$PWD/scripts/sanitizer.supp
mkdir -p "$build"
log=$build/sanitize.log

cmake -S . -B "$build" -DCFW_SANITIZE=ON -DCFW_BUILD_BENCH=OFF -DCMAKE_BUILD_TYPE=Debug \
  -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g1" > "$log" 2>&1 || { cat "$log"; exit 1; }
cmake --build "$build" -j"$(nproc)" >> "$log" 2>&1 || { tail -50 "$log"; exit 1; }

# The tests run cfw as a child process: these variables reach it too, so a report there fails
# its test as well. Exit code 86 tells a sanitizer's death apart from cfw's own codes (0-5).
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:exitcode=86:detect_stack_use_after_return=1:check_initialization_order=1:strict_init_order=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:exitcode=86:suppressions=$supp"
# use_tls=0: GCC 12's LeakSanitizer crashed at exit ("Tracer caught signal 11") reading a thread's
# dynamic TLS block list, whose entries for unloaded plugin libraries had bogus ranges (DTLS 12 at
# 0x1b55-0x400002c57, LSAN_OPTIONS=verbosity=1); TLS then stays out of the leak checker's roots.
# print_suppressions=0: a matched third-party suppression would otherwise print into outputs the tests compare.
export LSAN_OPTIONS="exitcode=86:use_tls=0:print_suppressions=0:suppressions=$supp"
ctest --test-dir "$build" --output-on-failure -j"$(nproc)"  # one test per core
echo "sanitize: the test suite passes under ASan + UBSan ($build)"
