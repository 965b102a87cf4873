#!/usr/bin/env python3
"""How much of a policy's slow-down under dropout is the drones it lost, not the policy.

A failed drone's share of the work must be done by the others, so even a perfect policy —
one that never wastes a step and hands work over instantly — slows down. Given a policy's
coverage time T0 without failures, a perfect policy needs N · T0 drone-steps of work and
finishes at the first T where the drone-steps available, ∫₀ᵀ n(t) dt with n(t) the drones
still flying, reach N · T0. This script computes that reference time for every scenario of a
dropout batch, from the failure times its replays recorded, and compares the means.

    oprc batch environments/oprc_env/nominal --policy online --drones 3 --out base.jsonl
    oprc batch environments/oprc_env/nominal --policy online --drones 3 --dropout 0.0005 --seeds 0..8 \
        --replays replays/ --out drop.jsonl
    python3 examples/python/dropout_reference.py base.jsonl drop.jsonl

Failures after the policy's own coverage time are not in its replay; the reference then
assumes none, so it can only be optimistic (lower) there.

It also gives the *expected* time of that perfect policy over the failure process itself
(docs/rules.md, *Dropout*: each step, while two drones or more fly, one of them fails with
probability p), not just over the seeds the batch drew: once for the work of the no-dropout run, and once
for a perfect policy that would finish exactly at the lower bound without dropout
(N · `lower_bound` drone-steps). The second says how much any policy that keeps its drones
busy must slow down, however good it is. Standard library only.
"""

import json
import statistics
import sys


def reference_time(drones, work, failure_times):
    """First time at which `drones` minus the failed ones have flown `work` drone-steps."""
    flying, now, done = drones, 0.0, 0.0
    for t in sorted(failure_times):
        if done + flying * (t - now) >= work:
            break
        done += flying * (t - now)
        now, flying = t, flying - 1
    return now + (work - done) / flying


def expected_times(drones, p, max_work):
    """`E[w]`: the expected time for `drones` drones, failing as docs/rules.md says with
    probability `p` per step, to fly `w` drone-steps, for every w up to `max_work`.

    Exact for the discrete process: at the start of each step one of k ≥ 2 drones fails with
    probability p, then every drone still flying does one drone-step of work, so
    `F_k(w) = 1 + p · F_{k−1}(w − (k − 1)) + (1 − p) · F_k(w − k)`, `F_1(w) = w`,
    `F_k(w) = 0` for w ≤ 0."""
    previous = list(range(max_work + 1))  # k = 1: the last drone never fails
    for k in range(2, drones + 1):
        current = [0.0] * (max_work + 1)
        for w in range(1, max_work + 1):
            fail = previous[max(0, w - (k - 1))]
            fly_on = current[max(0, w - k)]
            current[w] = 1 + p * fail + (1 - p) * fly_on
        previous = current
    return previous


def main(base_path, drop_path):
    base = {}
    with open(base_path) as f:
        for line in f:
            r = json.loads(line)
            if r.get("completed"):
                base[(r["env"], r["drones"])] = (r["time"], r.get("lower_bound"))
    rows = []
    plans = []
    with open(drop_path) as f:
        for line in f:
            r = json.loads(line)
            found = base.get((r["env"], r["drones"]))
            if found is None or not r.get("completed") or not r.get("replay"):
                continue
            t0, bound = found
            plans.append((r["drones"], r.get("dropout"), t0, bound))
            with open(r["replay"]) as replay:
                failures = [x["t"] for x in json.load(replay)["failures"]]
            ideal = reference_time(r["drones"], r["drones"] * t0, failures)
            rows.append((t0, r["time"], ideal))
    if not rows:
        sys.exit("no completed dropout scenario with a replay matches the base results")
    t0, actual, ideal = (statistics.mean(c) for c in zip(*rows))
    print(f"scenarios {len(rows)}")
    print(f"mean without dropout        {t0:9.1f}")
    print(f"mean with dropout           {actual:9.1f}  (+{100 * (actual / t0 - 1):.1f} %)")
    print(f"perfect-handover reference  {ideal:9.1f}  (+{100 * (ideal / t0 - 1):.1f} %)")
    if any(p is None for _, p, _, _ in plans):
        return  # lines from before `dropout` was recorded: no expectation
    print_expected("expected, perfect policy   ", [(n, p, t) for n, p, t, _ in plans])
    if all(bound for _, _, _, bound in plans):
        print_expected("expected, perfect at bound ", [(n, p, b) for n, p, _, b in plans])


def print_expected(label, plans):
    """The mean over `plans` (drones, p, no-dropout time T0) of the expected time of a
    perfect policy with N · T0 drone-steps of work, against the mean T0."""
    tables = {}
    for n, p, t0 in plans:
        tables[(n, p)] = max(tables.get((n, p), 0), n * t0)
    tables = {key: expected_times(key[0], key[1], work) for key, work in tables.items()}
    t0 = statistics.mean(t for _, _, t in plans)
    expected = statistics.mean(tables[(n, p)][n * t] for n, p, t in plans)
    print(f"{label} {expected:9.1f}  (+{100 * (expected / t0 - 1):.1f} % over {t0:.1f})")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: dropout_reference.py BASE.jsonl DROPOUT.jsonl")
    main(sys.argv[1], sys.argv[2])
