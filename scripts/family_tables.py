#!/usr/bin/env python3
"""The per-family tables of docs/results.md (issue 14).

For each map family of the benchmark suite (environments/suite/FAMILY/, made by
scripts/make_suite.sh) and for the nominal maps: every policy's mean coverage time and mean
coverage time / lower bound, with 1, 3 and 8 drones and no dropout.

The batches run through `oprc batch` and are kept in a cache folder (one JSON Lines file per
family, policy and drone count) with --resume, so a second run only prints; delete the cache
after changing a policy. `family_section()` returns the markdown, for a results script to
call; run as a program, this prints it.

usage: scripts/family_tables.py [--oprc BIN] [--cache DIR] [--jobs J]
                                [--families F,F…] [--drones N,N…] [--policies P,P…]
"""

import argparse
import json
import os
import subprocess
import sys

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
SUITE = os.path.join("environments", "suite")
NOMINAL = os.path.join("environments", "oprc_env", "nominal")
POLICIES = ["online", "lsp", "hsfp", "stc", "mstc", "mfc"]
DRONES = [1, 3, 8]
# Large suite maps take lsp with one drone over a million steps.
TIME_LIMIT = 5_000_000


def families():
    """The suite's families in name order, then the nominal maps."""
    names = sorted(os.listdir(os.path.join(ROOT, SUITE)))
    return [(name, os.path.join(SUITE, name)) for name in names] + [("nominal", NOMINAL)]


def batch_lines(oprc, cache, folder, family, policy, drones, jobs):
    """The result lines of `policy` with `drones` over `folder`, run if not cached."""
    out = os.path.join(cache, f"{family}-{policy}-{drones}.jsonl")
    command = [oprc, "batch", folder, "--policy", policy, "--drones", str(drones),
               "--time-limit", str(TIME_LIMIT), "--out", out, "--resume"]
    if jobs:
        command += ["--jobs", str(jobs)]
    subprocess.run(command, cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
    with open(out) as f:
        return [json.loads(line) for line in f if line.strip()]


def summary(lines):
    """(mean time, mean time / lower bound, maps completed, maps) over the valid maps."""
    # An invalid map (the nominal set has one) has no lower bound; it is no policy's failure.
    valid = [l for l in lines if l.get("lower_bound") is not None]
    done = [l for l in valid if l["completed"]]
    if not done:
        return None, None, 0, len(valid)
    mean = sum(l["time"] for l in done) / len(done)
    ratios = [l["time"] / l["lower_bound"] for l in done if l.get("lower_bound")]
    ratio = sum(ratios) / len(ratios) if ratios else None
    return mean, ratio, len(done), len(valid)


def cell(value, best, digits, done, total):
    if value is None:
        return "—"
    text = f"{value:.{digits}f}"
    if done < total:
        text += f" ({done}/{total})"
    return f"**{text}**" if best is not None and abs(value - best) < 1e-9 else text


def family_section(oprc=None, cache=None, jobs=None, only=None, drones=DRONES,
                   policies=POLICIES):
    """The markdown section: one table per family."""
    oprc = oprc or os.path.join(ROOT, "target", "release", "oprc")
    cache = cache or os.path.join(ROOT, "target", "results", "families")
    os.makedirs(cache, exist_ok=True)
    out = ["## Map families", "",
           "Mean coverage time and mean coverage time / lower bound per policy, no dropout, "
           "seed 0, on each family of the benchmark suite (`environments/suite/`, made by "
           "`scripts/make_suite.sh`) and on the nominal maps; the lowest of each column is "
           "bold, and a policy that did not complete every map shows how many it did "
           "(its means are over those). Made by `scripts/family_tables.py`.", ""]
    for family, folder in families():
        if only and family not in only:
            continue
        rows = {}
        maps = 0
        for policy in policies:
            for n in drones:
                s = summary(batch_lines(oprc, cache, folder, family, policy, n, jobs))
                rows[(policy, n)] = s
                maps = max(maps, s[3])
        best_time = {n: min((rows[(p, n)][0] for p in policies if rows[(p, n)][0] is not None
                             and rows[(p, n)][2] == rows[(p, n)][3]), default=None)
                     for n in drones}
        best_ratio = {n: min((rows[(p, n)][1] for p in policies if rows[(p, n)][1] is not None
                              and rows[(p, n)][2] == rows[(p, n)][3]), default=None)
                      for n in drones}
        out.append(f"### {family} ({maps} maps)")
        out.append("")
        heads = [f"time, {n} drone{'s' if n > 1 else ''}" for n in drones]
        heads += [f"time / bound, {n}" for n in drones]
        out.append("| policy | " + " | ".join(heads) + " |")
        out.append("|---|" + "---:|" * len(heads))
        for policy in policies:
            cells = []
            for n in drones:
                mean, _, done, total = rows[(policy, n)]
                cells.append(cell(mean, best_time[n], 1, done, total))
            for n in drones:
                _, ratio, done, total = rows[(policy, n)]
                cells.append(cell(ratio, best_ratio[n], 3, done, total))
            out.append(f"| `{policy}` | " + " | ".join(cells) + " |")
        out.append("")
    return "\n".join(out)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[1])
    parser.add_argument("--oprc", help="the oprc binary (default target/release/oprc)")
    parser.add_argument("--cache", help="result lines folder (default target/results/families)")
    parser.add_argument("--jobs", type=int, help="scenarios at once (default one per core)")
    parser.add_argument("--families", help="only these families, comma-separated")
    parser.add_argument("--drones", default=",".join(map(str, DRONES)))
    parser.add_argument("--policies", default=",".join(POLICIES))
    args = parser.parse_args()
    only = set(args.families.split(",")) if args.families else None
    try:
        text = family_section(args.oprc, args.cache, args.jobs, only,
                              [int(n) for n in args.drones.split(",")],
                              args.policies.split(","))
    except subprocess.CalledProcessError as e:
        sys.exit(f"family_tables.py: {' '.join(e.cmd)} failed with exit code {e.returncode}")
    print(text)


if __name__ == "__main__":
    main()
