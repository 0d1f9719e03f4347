#!/usr/bin/env bash
# CI step: the plugin SDK as a third party sees it. Installs cfw from an existing build into a
# temporary prefix, then, against that installed tree only (CMAKE_PREFIX_PATH=prefix, the examples
# copied out of the source tree, no source include directory on any compile line):
#   1. the installed files: every public header and nothing private; each header compiles alone
#      through find_package(cfw) / cfw::framework; the package names no source or build path;
#   2. the installed cfw runs without LD_LIBRARY_PATH (RUNPATH $ORIGIN/../lib) and finds the
#      installed plugins beside libcfw; no installed ELF file (cfw's or the examples') has an empty
#      or relative RPATH/RUNPATH entry (scripts/check_runpath.sh);
#   3. every example in examples/ configures with find_package(cfw), builds and installs into a
#      second prefix; cfw lists and runs them through CFW_PLUGIN_PATH and --plugin-path, and
#      refuses a constrained problem for the bounds-only gradient_descent solver;
#   4. cfw_check_plugins (examples/check_plugins) passes the conformance checks on the examples,
#      and fails on a plugin set up to fail.
# Fails loudly (the failing command's output, then "check_sdk: FAILED: ...") and removes its
# temporary directory in every case.
#   scripts/check_sdk.sh [BUILD_DIR]     (default: build, as scripts/setup.sh makes it)
set -euo pipefail
cd "$(dirname "$0")/.."
source_dir=$PWD
build=$(realpath "${1:-build}")
[[ -f $build/CMakeCache.txt && -x $build/bin/cfw ]] || { echo "check_sdk: no built cfw in $build" >&2; exit 1; }

work=$(mktemp -d "${TMPDIR:-/tmp}/cfw-sdk.XXXXXX")
trap 'rm -rf "$work"' EXIT
prefix=$work/cfw          # cfw, installed
third=$work/thirdparty    # the examples, installed
plugins=$third/lib/cfw/plugins
out=$work/out.txt
started=$SECONDS
unset LD_LIBRARY_PATH CFW_PLUGIN_PATH

step() { echo "check_sdk: [$((SECONDS - started)) s] $*"; }
fail() { echo "check_sdk: FAILED: $*" >&2; exit 1; }
# expect CODE COMMAND...: runs COMMAND, its output in $out; any other exit status fails.
expect() {
  local code=$1 status=0
  shift
  "$@" > "$out" 2>&1 || status=$?
  [[ $status == "$code" ]] || { cat "$out" >&2; fail "exit status $status (expected $code): $*"; }
}
# contains TEXT...: each TEXT occurs in the last command's output.
contains() {
  local text
  for text in "$@"; do grep -qF -- "$text" "$out" || { cat "$out" >&2; fail "expected '$text' in the output above"; }; done
}
# final_objective: the "final objective" of the last cfw run's summary.
final_objective() { awk '$1 == "final" && $2 == "objective" { print $3 }' "$out"; }

step "installing $build into $prefix"
expect 0 cmake --install "$build" --prefix "$prefix"

step "installed files"
installed=$(cd "$prefix/include" && ls cfw)
public=$(cd framework/include && ls cfw)
[[ $installed == "$public" ]] || fail "installed headers ($installed) differ from framework/include/cfw ($public)"
for private in framework/src/*/*.hpp; do
  [[ ! -e $prefix/include/cfw/$(basename "$private") ]] || fail "private header $(basename "$private") was installed"
done
for file in bin/cfw lib/libcfw.so lib/libcfw_conformance.so lib/cmake/cfw/cfwConfig.cmake lib/cmake/cfw/cfwConfigVersion.cmake \
            lib/cmake/cfw/CfwPlugin.cmake lib/cfw/plugins/cfw_model_sevenpoint.so lib/cfw/plugins/cfw_objective_rms.so \
            lib/cfw/plugins/cfw_solver_ipopt.so lib/cfw/plugins/cfw_solver_nlopt.so; do
  [[ -e $prefix/$file ]] || fail "$prefix/$file was not installed"
done
! grep -rqF -e "$source_dir" -e "$build" "$prefix/lib/cmake/cfw" || fail "the installed CMake package names the source or build tree"
expect 0 "$source_dir/scripts/check_runpath.sh" "$prefix"
for binary in bin/cfw lib/cfw/plugins/cfw_objective_rms.so; do
  runpath=$(readelf -d "$prefix/$binary" | sed -n 's/.*R\(UN\)\?PATH.*\[\(.*\)\]/\2/p')
  [[ $runpath == *'$ORIGIN'* && $runpath != *"$build"* ]] || fail "$binary has RUNPATH '$runpath'"
done

step "each installed header compiles on its own (find_package(cfw), cfw::framework)"
mkdir -p "$work/headers"
for header in $installed; do
  printf '#include <cfw/%s>\n#include <cfw/%s>\n' "$header" "$header" > "$work/headers/${header%.hpp}.cpp"
done
cat > "$work/headers/CMakeLists.txt" <<'EOF'
cmake_minimum_required(VERSION 3.20)
project(cfw_headers LANGUAGES CXX)
find_package(cfw REQUIRED)
file(GLOB sources ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(headers OBJECT ${sources})
target_link_libraries(headers PRIVATE cfw::framework)
target_compile_options(headers PRIVATE -Wall -Wextra -Werror)
EOF
expect 0 cmake -S "$work/headers" -B "$work/build/headers" -DCMAKE_PREFIX_PATH="$prefix"
expect 0 cmake --build "$work/build/headers" -j"$(nproc)"

step "the installed cfw runs without LD_LIBRARY_PATH and finds its plugins beside libcfw"
expect 0 "$prefix/bin/cfw" plugins
contains "lib/cfw/plugins/cfw_model_sevenpoint.so" "lib/cfw/plugins/cfw_solver_ipopt.so"
! grep '^  file: ' "$out" | grep -vF "  file: $prefix/" || fail "the installed cfw lists plugins outside $prefix"
expect 0 "$prefix/bin/cfw" run --model sevenpoint --objective rms --solver ipopt
contains "converged" "394.59"

step "building the examples against $prefix only"
cp -r examples "$work/src"
examples=(model_scaled_links objective_peak_moment solver_gradient_descent check_plugins)
for example in "${examples[@]}"; do
  expect 0 cmake -S "$work/src/$example" -B "$work/build/$example" -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_INSTALL_PREFIX="$third" -DCMAKE_EXPORT_COMPILE_COMMANDS=ON
  grep -qxF "cfw_DIR:PATH=$prefix/lib/cmake/cfw" "$work/build/$example/CMakeCache.txt" ||
    fail "$example: find_package(cfw) did not find $prefix"
  ! grep -qF "$source_dir" "$work/build/$example/compile_commands.json" || fail "$example compiles with the source tree"
done
# One compile each: build them side by side.
pids=()
for example in "${examples[@]}"; do
  cmake --build "$work/build/$example" > "$work/build-$example.log" 2>&1 & pids+=($!)
done
for i in "${!examples[@]}"; do
  wait "${pids[$i]}" || { cat "$work/build-${examples[$i]}.log" >&2; fail "building ${examples[$i]}"; }
done
for example in "${examples[@]}"; do expect 0 cmake --install "$work/build/$example"; done
for plugin in cfw_model_scaled_links cfw_objective_peak_moment cfw_solver_gradient_descent; do
  [[ -e $plugins/$plugin.so ]] || fail "$plugin.so was not installed in $plugins"
  # Outside cfw's prefix, a plugin records the libdir of the cfw it was built against.
  # grep reads all of ldd's output: with -q it may exit first, and pipefail then sees ldd's SIGPIPE.
  ldd "$plugins/$plugin.so" | grep -F "libcfw.so.0 => $prefix/lib/libcfw.so.0" > /dev/null ||
    fail "$plugin.so does not resolve libcfw in $prefix"
done

expect 0 "$source_dir/scripts/check_runpath.sh" "$third"

step "cfw lists and runs the examples through CFW_PLUGIN_PATH and --plugin-path"
cfw=$prefix/bin/cfw
expect 0 env CFW_PLUGIN_PATH="$plugins" "$cfw" plugins
contains "scaled_links" "peak_moment" "gradient_descent" "$plugins/cfw_solver_gradient_descent.so" "min_scale" "power"
expect 0 env CFW_PLUGIN_PATH="$plugins" "$cfw" run --model scaled_links --objective peak_moment --solver gradient_descent
contains "solver                gradient_descent" "converged"
# With wider bounds link 1's optimal scale is inside them (1.37): gradient_descent iterates, and
# must reach Ipopt's optimum.
wide=(--model scaled_links --model-opt min_scale=0.2 --model-opt max_scale=5 --objective peak_moment)
expect 0 env CFW_PLUGIN_PATH="$plugins" "$cfw" run "${wide[@]}" --solver gradient_descent
contains "converged"
descent=$(final_objective)
expect 0 "$cfw" run --plugin-path "$plugins" "${wide[@]}" --solver ipopt
contains "converged"
ipopt=$(final_objective)
awk -v a="$descent" -v b="$ipopt" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(a > 0 && d <= 1e-6 * b) }' ||
  fail "gradient_descent ($descent) and ipopt ($ipopt) disagree on scaled_links + peak_moment"
expect 0 "$cfw" run --plugin-path "$plugins" --model sevenpoint --model-opt nonnegative=true \
  --objective peak_moment --objective-opt joint=2 --objective-opt moment=constraint --solver ipopt
contains "converged"
expect 0 "$cfw" run --plugin-path "$plugins" --model scaled_links --objective rms --solver gradient_descent
contains "converged"
# The kernel refuses what the bounds-only solver declares it cannot take, before solving.
expect 2 "$cfw" run --plugin-path "$plugins" --model sevenpoint --objective rms --solver gradient_descent
contains "solver gradient_descent cannot take linear inequality constraints: this problem has 6" \
  "use --solver ipopt or nlopt"

step "conformance checks on the examples (cfw_check_plugins)"
check=$third/bin/cfw_check_plugins
expect 0 "$check" --plugin-path "$plugins" model/scaled_links objective/peak_moment \
  objective/peak_moment -o moment=constraint -o power=4 -o joint=3 solver/gradient_descent
contains "PASS model scaled_links" "PASS objective peak_moment" "PASS solver gradient_descent" \
  "objective peak_moment: gradient max relative error" "objective peak_moment: hessian max relative error"
expect 0 "$check" --plugin-path "$plugins" --model scaled_links objective/peak_moment objective/rms
expect 1 "$check" --plugin-path "$plugins" objective/peak_moment -o joint=7
contains "FAIL objective peak_moment [prepare]" "option joint=7 is invalid"

step "passed in $((SECONDS - started)) s"
