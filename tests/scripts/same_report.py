#!/usr/bin/env python3
"""Exits 0 when the JSON reports given are equal once their timings are removed.

Timings (control rates, solve and validator times) differ from run to run;
everything else a benchmark program reports must not.
"""
import json
import re
import sys

TIMING = re.compile(r"^(hz_.*|time_.*|.*_seconds|seconds)$")


def without_timings(value):
    if isinstance(value, dict):
        return {k: without_timings(v) for k, v in value.items() if not TIMING.match(k)}
    if isinstance(value, list):
        return [without_timings(v) for v in value]
    return value


def first_difference(a, b, where="report"):
    if type(a) is not type(b):
        return where
    if isinstance(a, dict):
        for key in sorted(set(a) | set(b)):
            if key not in a or key not in b:
                return f"{where}.{key}"
            found = first_difference(a[key], b[key], f"{where}.{key}")
            if found:
                return found
        return None
    if isinstance(a, list):
        if len(a) != len(b):
            return f"{where} (length {len(a)} vs {len(b)})"
        for i, (x, y) in enumerate(zip(a, b)):
            found = first_difference(x, y, f"{where}[{i}]")
            if found:
                return found
        return None
    return None if a == b else f"{where}: {a!r} vs {b!r}"


def main(paths):
    if len(paths) < 2:
        sys.exit("usage: same_report.py REPORT.json REPORT.json [...]")
    reports = []
    for path in paths:
        with open(path) as f:
            reports.append(without_timings(json.load(f)))
    for path, report in zip(paths[1:], reports[1:]):
        difference = first_difference(reports[0], report)
        if difference:
            sys.exit(f"{paths[0]} and {path} differ at {difference}")
    print(f"{len(paths)} reports identical but for their timings")


if __name__ == "__main__":
    main(sys.argv[1:])
