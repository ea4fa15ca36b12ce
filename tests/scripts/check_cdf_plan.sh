#!/usr/bin/env bash
# check_cdf_plan.sh BIN_DIR SOURCE_DIR WORK_DIR: cdf_plan on the paper's
# two-link problem given as a MoveIt PlanningScene YAML, with CDF-MPPI+guided
# and RRTConnect (each path free under the exact checker at 0.001 rad, else
# cdf_plan exits non-zero), a planner parameter set by --param and recorded
# in the path file, and its refusals of a start in collision and of a goal of
# the wrong length, of an unknown held joint, of an unknown or refused
# planner parameter.
set -euo pipefail
bin=$1 src=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
cd "$work"
plan() {
  "$bin/cdf_plan" --urdf "$src/robots/two_link/two_link.urdf" \
    --scene "$src/tests/data/two_link_scene.yaml" --time 5 "$@"
}
for planner in CDF-MPPI+guided RRTConnect; do
  plan --start "2.1 1.2" --goal "-2.1 -0.9" --planner "$planner" --out "path_$planner"
  test -s "path_$planner.json"
  test -s "path_$planner.csv"
  grep -q '"dense_check_free": true' "path_$planner.json"
done
plan --start "2.1 1.2" --goal "-2.1 -0.9" --param samples=123 guide_plan_seconds=0.5 \
  --out path_param
grep -q '"samples": "123"' path_param.json
grep -q '"guide_plan_seconds": "0.5"' path_param.json
grep -q '"control steps INTEGER"' path_param.json
refused() {  # refused EXPECTED_TEXT ARGS...: cdf_plan fails, naming what is wrong
  local expected=$1
  shift
  if plan "$@" 2>err.txt; then echo "cdf_plan accepted $*" >&2; exit 1; fi
  grep -q "$expected" err.txt || { cat err.txt >&2; exit 1; }
}
refused "start is in collision: link" --start "-0.7853982 0" --goal "-2.1 -0.9"
refused "goal: configuration has 3 values" --start "2.1 1.2" --goal "-2.1 -0.9 0.3"
refused "is not a number" --start "2.1 one" --goal "-2.1 -0.9"
refused "held joint 'gripper' is not a joint of the robot" --start "2.1 1.2" --goal "-2.1 -0.9" \
  --joints gripper=0.02
refused "is not NAME=VALUE" --start "2.1 1.2" --goal "-2.1 -0.9" --joints 0.02
refused "has no parameter 'sample' (it has: activation_distance" --start "2.1 1.2" \
  --goal "-2.1 -0.9" --param sample=10
refused "refuses samples = '0'" --start "2.1 1.2" --goal "-2.1 -0.9" --param samples=0
echo "cdf_plan: two planners solved, one with parameters; seven bad queries refused"
