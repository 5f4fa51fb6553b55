#!/usr/bin/env python3
"""Runs sable's validation tests and prints their measured figures beside the closed forms.

    python3 scripts/validation_table.py [BUILD_DIR]     (default build/release)

Each test records "measured:<quantity> [unit]" and "expected:<quantity> [unit]" properties
(tests/support/record.hpp); this script runs the test programs with --gtest_output=json, one
thread each, and prints a Markdown table: test, quantity, measured, expected, relative error.
The table in docs/validation.md is this script's output.
"""
import json
import os
import subprocess
import sys
import tempfile

build = sys.argv[1] if len(sys.argv) > 1 else "build/release"
programs = ["laws_tests", "sim_tests"]
filters = {"laws_tests": "*HertzImpact*:*LinearRestitution*", "sim_tests": "*Incline*:Energy.Elastic*"}

rows = []
with tempfile.TemporaryDirectory() as tmp:
    for prog in programs:
        out = os.path.join(tmp, prog + ".json")
        exe = os.path.join(build, "tests", prog)
        env = dict(os.environ, OMP_NUM_THREADS="1")
        r = subprocess.run([exe, "--gtest_filter=" + filters[prog], "--gtest_output=json:" + out], env=env,
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        if not os.path.exists(out):
            sys.exit(f"{exe} wrote no report (exit {r.returncode}): {r.stderr.strip()}")
        with open(out) as f:
            report = json.load(f)
        for suite in report["testsuites"]:
            for t in suite["testsuite"]:
                name = f'{suite["name"]}.{t["name"]}'
                status = "fail" if t.get("failures") else "pass"
                for key, value in t.items():
                    if not key.startswith("measured:"):
                        continue
                    q = key[len("measured:"):]
                    m = float(value)
                    e = float(t.get("expected:" + q, "nan"))
                    rel = abs(m - e) / abs(e) if e != 0 else abs(m - e)
                    rows.append((name, q, m, e, rel, status))

print("| test | quantity | measured | closed form | rel. error (abs. if 0) | test |")
print("|---|---|---|---|---|---|")
for name, q, m, e, rel, status in rows:
    print(f"| `{name}` | {q} | {m:.10g} | {e:.10g} | {rel:.2e} | {status} |")
