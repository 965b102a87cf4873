#!/usr/bin/env python3
"""How much of a policy's slow-down under dropout is the drones it lost, not the policy.

A failed drone's share of the work must be done by the others, so even a perfect policy —
one that never wastes a step and hands work over instantly — slows down. Given a policy's
coverage time T0 without failures, a perfect policy needs N · T0 drone-steps of work and
finishes at the first T where the drone-steps available, ∫₀ᵀ n(t) dt with n(t) the drones
still flying, reach N · T0. This script computes that reference time for every scenario of a
dropout batch, from the failure times its replays recorded, and compares the means.

    oprc batch MAPS --policy online --drones 3 --out base.jsonl
    oprc batch MAPS --policy online --drones 3 --dropout 0.0005 --seeds 0..8 \
        --replays replays/ --out drop.jsonl
    python3 examples/python/dropout_reference.py base.jsonl drop.jsonl

Failures after the policy's own coverage time are not in its replay; the reference then
assumes none, so it can only be optimistic (lower) there. Standard library only.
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


def main(base_path, drop_path):
    base = {}
    with open(base_path) as f:
        for line in f:
            r = json.loads(line)
            if r.get("completed"):
                base[(r["env"], r["drones"])] = r["time"]
    rows = []
    with open(drop_path) as f:
        for line in f:
            r = json.loads(line)
            t0 = base.get((r["env"], r["drones"]))
            if t0 is None or not r.get("completed") or not r.get("replay"):
                continue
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


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: dropout_reference.py BASE.jsonl DROPOUT.jsonl")
    main(sys.argv[1], sys.argv[2])
