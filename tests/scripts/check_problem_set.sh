#!/usr/bin/env bash
# check_problem_set.sh BIN_DIR SOURCE_DIR WORK_DIR: ompl_bench --problems on a
# set of two two-link problems (the paper's pair both ways, in the MoveIt
# scene): one log per problem and a benchmark.db holding both experiments;
# shards 1/2 and 2/2 write one log each; a set whose second problem has a
# start of the wrong length is refused, naming it, before anything is written.
set -euo pipefail
bin=$1 src=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
cd "$work"
write_set() {  # write_set FILE SECOND_START
  cat >"$1" <<YAML
robot:
  urdf: $src/robots/two_link/two_link.urdf
problems:
  - name: paper
    scene: $src/tests/data/two_link_scene.yaml
    start: [2.1, 1.2]
    goal: [-2.1, -0.9]
  - name: paper_back
    scene: $src/tests/data/two_link_scene.yaml
    start: $2
    goal: [2.1, 1.2]
YAML
}
bench() { "$bin/ompl_bench" --runs 2 --time 1 --planners CDF-MPPI,RRTConnect "$@" 2>>stderr.txt; }
experiments() {  # experiments DB: the experiment names in the database, one line
  python3 - "$1" <<'PY'
import sqlite3, sys
rows = sqlite3.connect(sys.argv[1]).execute(
    "SELECT e.name, COUNT(r.id) FROM experiments e JOIN runs r ON r.experimentid = e.id "
    "GROUP BY e.name ORDER BY e.name").fetchall()
print(" ".join(f"{name}:{count}" for name, count in rows))
PY
}
write_set set.yaml "[-2.1, -0.9]"
bench --problems set.yaml --out all --json all.json >table.txt
test -s all/paper.log
test -s all/paper_back.log
# 6 configurations (4 of CDF-MPPI, RRTConnect with either validator) x 2 runs each.
found=$(experiments all/benchmark.db)
[ "$found" = "paper:12 paper_back:12" ] || { echo "benchmark.db holds '$found'" >&2; exit 1; }
grep -q "^RRTConnect .* 100.0 " table.txt || { cat table.txt >&2; exit 1; }
python3 - all.json <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert [p["name"] for p in r["problems"]] == ["paper", "paper_back"], r["problems"]
for m in r["methods"]:
    assert m["runs"] == 4 and "time_median" in m and "length_median" in m, m
PY
for i in 1 2; do
  bench --problems set.yaml --shard "$i/2" --out "shard_$i" >/dev/null
  [ "$(ls "shard_$i"/*.log | wc -l)" = 1 ] || { ls "shard_$i" >&2; exit 1; }
done
test -s shard_1/paper.log
test -s shard_2/paper_back.log
[ "$(experiments shard_2/benchmark.db)" = "paper_back:12" ]
# The merge the README gives for a job array's logs.
ompl_benchmark_statistics shard_*/*.log -d merged.db >/dev/null
[ "$(experiments merged.db)" = "paper:12 paper_back:12" ]

write_set bad.yaml "[-2.1, -0.9, 0.3]"
if "$bin/ompl_bench" --runs 2 --time 1 --problems bad.yaml --out bad 2>err.txt; then echo "a bad set was accepted" >&2; exit 1; fi
grep -q "bad.yaml: problem 'paper_back' start: configuration has 3 values" err.txt ||
  { cat err.txt >&2; exit 1; }
[ ! -e bad ] || { echo "a refused set wrote into its --out:" >&2; ls -R bad >&2; exit 1; }
echo "ompl_bench --problems: two logs and their database, two shards, a bad set refused"
