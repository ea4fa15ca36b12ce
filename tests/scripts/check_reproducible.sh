#!/usr/bin/env bash
# check_reproducible.sh BIN_DIR WORK_DIR PROGRAM: runs a short command of
# PROGRAM three times (with 1, 2 and 2 worker threads where it has workers)
# and checks that the JSON reports are identical but for their timings.
set -euo pipefail
bin=$1 work=$2 program=$3
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work"
mkdir -p "$work"
cd "$work"
case $program in
  bench_two_link)
    for run in a:1 b:2 c:2; do
      "$bin/bench_two_link" --trials 6 --seed 3 --methods cdf_mppi,random_sampling,qp_ipopt \
        --threads "${run#*:}" --json "${run%%:*}.json" >/dev/null
    done ;;
  bench_panda)
    "$bin/cdf_build" --robot panda --preset small --out small.cdflib >/dev/null
    for run in a:1 b:2 c:2; do
      "$bin/bench_panda" --scenario 2 --trials 2 --seed 5 --library small.cdflib \
        --methods cdf_mppi_spheres,cdf_mppi_safe_arrive_guided_spheres \
        --threads "${run#*:}" --json "${run%%:*}.json" >/dev/null
    done ;;
  ompl_bench)
    for run in a b c; do
      "$bin/ompl_bench" --problem two_link --runs 3 --time 2 --planners CDF-MPPI,RRTConnect \
        --segments 50 --out "logs_$run" --json "$run.json" >/dev/null
    done ;;
  *) echo "check_reproducible.sh: unknown program '$program'" >&2; exit 2 ;;
esac
python3 "$here/same_report.py" a.json b.json c.json
