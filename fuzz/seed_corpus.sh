#!/usr/bin/env bash
# Writes a seed corpus per fuzz target into DIR/<target>/ from the shipped inputs (data/,
# bench/cases/), the bad inputs (tests/bad_inputs/) and the inputs written inline in the tests
# (their raw and quoted string literals of the right kind). Usage: fuzz/seed_corpus.sh DIR
set -euo pipefail
cd "$(dirname "$0")/.."
out=$1
rm -rf "$out"
mkdir -p "$out"/{robot_yaml,urdf,trajectory_yaml,trajectory_csv,options,plot_csv,case_file}

# String literals of the tests' sources (R"(...)" raw, and "..." with \n and \" unescaped) that
# match a pattern, one file each: literals TARGET PATTERN FILES...
literals() {
  local target=$1 pattern=$2
  shift 2
  perl -0777 -ne '
    BEGIN { $n = 0; ($dir, $pattern) = splice(@ARGV, 0, 2); }
    my @found;
    push @found, $1 while /R"\((.*?)\)"/sg;
    while (/"((?:[^"\\\n]|\\.)*)"/g) { my $s = $1; $s =~ s/\\n/\n/g; $s =~ s/\\"/"/g; $s =~ s/\\\\/\\/g; push @found, $s; }
    for my $s (@found) {
      next unless $s =~ /$pattern/ && length($s) > 8;
      open(my $f, ">", sprintf("%s/%s_%03d", $dir, $ARGV =~ s{.*/}{}r, $n++)) or die; print $f $s; close $f;
    }' "$out/$target" "$pattern" "$@"
}

cp data/robots/*.yaml "$out/robot_yaml/"
literals robot_yaml '(?m)^links:' tests/unit_robot.cpp tests/cli_commands.cpp tests/plugins_models.cpp
cp data/robots/*.urdf "$out/urdf/"
literals urdf '<robot' tests/unit_urdf.cpp tests/cli_commands.cpp
cp data/trajectories/*.yaml "$out/trajectory_yaml/"
literals trajectory_yaml '^type: ' tests/unit_trajectory.cpp tests/cli_commands.cpp
printf 'type: csv\nfile: samples.csv\nsmoothing: [0.01, 0, 0, 0.1, 0, 0]\n' > "$out/trajectory_yaml/csv.yaml"
printf 'type: tasks\ntasks:\n  - {name: a, trajectory: part.yaml, weight: 2}\n  - {name: b, trajectory: samples.csv}\n' \
  > "$out/trajectory_yaml/tasks.yaml"
literals trajectory_csv '^[-0-9.,e\n time,q1d#]+$' tests/unit_trajectory.cpp
printf 'time,q1\n0,0\n0.5,0.1\n1,0.4\n1.5,0.9\n2,1.6\n' > "$out/trajectory_csv/positions.csv"
printf '0,0,0,1\n1,0.5,1,0\n2,1,1,-1\n3,1.5,0,0\n' > "$out/trajectory_csv/derivatives.csv"
printf 'flag=true\ncount=7\nscale=1e-3\nlabel=a b\nmode=constraint\nweights=1,2.5,-3\nnative.tol=1e-8\n' \
  > "$out/options/all"
printf 'scale=nan\n' > "$out/options/nan"
printf 'count=12x\n' > "$out/options/int"
# Reaction CSVs as cfw analyze/run --csv write them: a header of 10 columns per joint, then samples.
header="time" row0="0" row1="0.5" row2="1"
for j in 1 2; do
  header+=",f${j}_x,f${j}_y,f${j}_z,n${j}_x,n${j}_y,n${j}_z,f${j},n${j},n${j}_constraint,drive${j}"
  row0+=",1,0,0,0,1,0,1,1,0.5,0.5" row1+=",0,2,0,0,0,2,2,2,1,1" row2+=",0,0,3,3,0,0,3,3,1.5,1.5"
done
printf '%s\n%s\n%s\n%s\n' "$header" "$row0" "$row1" "$row2" > "$out/plot_csv/reactions.csv"
printf '%s\n%s\n%s\n\f%s\n%s\n%s\n' "$header" "$row0" "$row1" "$header" "$row0" "$row1" > "$out/plot_csv/run"
cp bench/cases/*.yaml "$out/case_file/"
literals case_file '(?m)^cases:' tests/cli_bench.cpp
printf 'solvers: [ipopt]\ncases:\n  - {name: arm, robot: robot.yaml, trajectory: trajectory.yaml, model: sevenpoint, objective: rms}\n' \
  > "$out/case_file/local.yaml"

# The bad inputs, each to the target of its kind.
for file in tests/bad_inputs/*; do
  [ -f "$file" ] || continue
  case "$file" in
    # Valid but large by design (they test the memory estimate, not the parser): seconds per run
    # under ASan, past the fuzzers' 10 s timeout.
    */trajectory_million.yaml | */trajectory_tasks_huge.yaml | */robot_1000_links.yaml) ;;
    */robot_*.yaml) cp "$file" "$out/robot_yaml/" ;;
    *.urdf) cp "$file" "$out/urdf/" ;;
    */trajectory_*.yaml) cp "$file" "$out/trajectory_yaml/" ;;
    */trajectory_*.csv) cp "$file" "$out/trajectory_csv/" ;;
    */case_*.yaml) cp "$file" "$out/case_file/" ;;
  esac
done
for directory in tests/bad_inputs/plot_*/; do
  for file in "$directory"*.csv; do cp "$file" "$out/plot_csv/$(basename "$directory")_$(basename "$file")"; done
done
for target in "$out"/*; do echo "seed_corpus: $(ls "$target" | wc -l) inputs for $(basename "$target")"; done
