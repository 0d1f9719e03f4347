#!/usr/bin/env bash
# libFuzzer on every parser (docs/development.md, "Fuzzing"): builds fuzz/ with clang, ASan and UBSan in
# build-fuzz (only the targets and the plugins the case-file target loads), seeds each target from
# fuzz/seed_corpus.sh, and runs each for SECONDS (default 20). Any crash, hang (> 10 s on one
# input), memory blow-up (> 2 GB), leak, sanitizer report or exception of a type the CLI would
# call an internal error fails the script; the input is left in build-fuzz/findings/.
# Usage: scripts/fuzz.sh [SECONDS [TARGET...]]   (targets without the fuzz_ prefix)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-20}
shift || true
targets=("$@")
((${#targets[@]})) || targets=(robot_yaml urdf trajectory_yaml trajectory_csv options plot_csv case_file)
build=build-fuzz

log=$(mktemp); trap 'rm -f "$log"' EXIT
echo "fuzz: building ${targets[*]} in $build (clang, ASan, UBSan)"
if ! { cmake -S . -B "$build" -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1" \
         -DCFW_BUILD_FUZZERS=ON -DCFW_BUILD_TESTS=OFF -DCFW_BUILD_BENCH=OFF -DCFW_WITH_MPI=OFF &&
       cmake --build "$build" -j2 --target "${targets[@]/#/fuzz_}"; } > "$log" 2>&1; then
  tail -40 "$log"; echo "fuzz: FAILED: the build"; exit 1
fi

fuzz/seed_corpus.sh "$build/seeds" > /dev/null
mkdir -p "$build/findings"
failed=()
for target in "${targets[@]}"; do
  corpus="$build/corpus/$target"  # grows across runs of this script on one machine
  mkdir -p "$corpus"
  if "$build/bin/fuzz_$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=8192 \
       -dict="fuzz/$target.dict" -artifact_prefix="$build/findings/$target-" -print_final_stats=1 \
       "$corpus" "$build/seeds/$target" > "$log" 2>&1; then
    echo "fuzz: $target: $(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$') runs in ${seconds} s, $(ls "$corpus" | wc -l) inputs in the corpus, no finding"
  else
    grep -v '^#[0-9]' "$log" | tail -40
    echo "fuzz: $target: FINDING (input in $build/findings/$target-*)"
    failed+=("$target")
  fi
done
if ((${#failed[@]})); then echo "fuzz: FAILED: ${failed[*]}"; exit 1; fi
echo "fuzz: every target ran ${seconds} s without a finding"
