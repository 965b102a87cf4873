#!/usr/bin/env python3
"""How much a policy could gain from a better High scan, everything else unchanged.

A High drone sees the 3×3 block around it. A diagonal step (14 steps) newly sees at most five
cells and a cardinal one (10 steps) at most three, so no High move reveals cells faster than
2.8 steps a cell. From a batch's replays this script counts, per scenario, the drone-steps spent
in High moves (those that reveal nothing included) and the cells they revealed, and asks: had
every High move cost RATE steps per cell it revealed (2.8 by default, the ideal), when would the
team have finished? The saved drone-steps are taken off evenly, T' = T − (H − RATE · c) / N,
as if the drones still ended together (the `online` policy's Close tours end within a step of
each other); with failures that share is too small, so use it on batches without dropout. Low moves, Ascend and Descend, and what the drones do at Low are kept as they were,
so this is a what-if for one part of a policy, not a lower bound on coverage time.

    oprc batch environments/oprc_env/nominal --policy online --drones 3 --replays replays/ --out runs.jsonl
    python3 examples/python/high_scan_headroom.py replays/ 2.8 3.14

Prints, per RATE, the mean coverage time and the mean with that High scan. Standard library only.
"""

import glob
import json
import os
import statistics
import sys

STEPS = {
    "North": (0, 1),
    "South": (0, -1),
    "East": (1, 0),
    "West": (-1, 0),
    "NE": (1, 1),
    "NW": (-1, 1),
    "SE": (1, -1),
    "SW": (-1, -1),
}


def high_moves(replay):
    """(drone-steps in High moves, cells they revealed) for one replay, replayed from its
    commands with the rules of docs/rules.md (the history holds rejected commands too)."""
    cells = set()
    for y, line in enumerate(replay["environment"].split("\n")):
        for x, ch in enumerate(line):
            if ch in "HL":
                cells.add((x, y))
    start = tuple(replay["start"])
    drones = range(1, replay["drones"] + 1)
    at = {d: start for d in drones}
    high = {d: False for d in drones}
    free_at = {d: 0 for d in drones}
    failed_at = {f["drone"]: f["t"] for f in replay.get("failures", [])}
    seen = {start}
    events = []
    for step in replay["history"]:
        t, commanded = step["t"], set()
        for drone, action in step["commands"]:
            if drone in commanded or t < free_at.get(drone, t + 1) or failed_at.get(drone, t + 1) <= t:
                continue  # a second command, a busy drone or a failed one: rejected
            commanded.add(drone)
            if action == "Hover":
                free_at[drone] = t + 1
                continue
            if "MoveVertical" in action:
                if (action["MoveVertical"] == "Ascend") == high[drone]:
                    continue  # Ascend when High, Descend when Low: rejected
                move, duration = None, 10
                high[drone] = action["MoveVertical"] == "Ascend"
            else:
                cardinal = "MoveCardinal" in action
                move = STEPS[action["MoveCardinal" if cardinal else "MoveIntercardinal"]]
                duration = 10 if cardinal else 14
                to = (at[drone][0] + move[0], at[drone][1] + move[1])
                if to not in cells:
                    continue  # out of bounds: rejected
                at[drone] = to
            free_at[drone] = t + duration
            events.append((t + duration, drone, at[drone], high[drone], move is not None, duration))
    # Observe in the order the actions complete; an action a failure cut short sees nothing.
    events.sort(key=lambda e: (e[0], e[1]))
    steps = revealed = 0
    for done, drone, (x, y), is_high, horizontal, duration in events:
        if failed_at.get(drone, done) < done:
            continue
        view = [(x + dx, y + dy) for dx in (-1, 0, 1) for dy in (-1, 0, 1)] if is_high else [(x, y)]
        new = [q for q in view if q in cells and q not in seen]
        seen.update(new)
        if is_high and horizontal:
            steps += duration
            revealed += len(new)
    return steps, revealed


def main(folder, rates):
    runs = []
    for path in sorted(glob.glob(os.path.join(folder, "*.json"))):
        with open(path) as f:
            replay = json.load(f)
        result = replay.get("result") or {}
        if not result.get("completed"):
            continue
        steps, revealed = high_moves(replay)
        runs.append((result["time"], replay["drones"], steps, revealed))
    if not runs:
        sys.exit(f"no completed replays in {folder}")
    steps = sum(r[2] for r in runs)
    revealed = sum(r[3] for r in runs)
    print(f"{len(runs)} completed scenarios: mean coverage time {statistics.mean(r[0] for r in runs):.1f}")
    print(f"High moves: {steps} drone-steps for {revealed} cells, {steps / max(revealed, 1):.2f} steps a cell")
    for rate in rates:
        mean = statistics.mean(t - (s - rate * c) / n for t, n, s, c in runs)
        print(f"High moves at {rate:.2f} steps a cell revealed: mean {mean:.1f}")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit("usage: high_scan_headroom.py REPLAY_DIR [RATE …]")
    try:
        chosen = [float(a) for a in sys.argv[2:]] or [2.8]
    except ValueError:
        sys.exit("each RATE must be a number of steps per cell, such as 2.8")
    main(sys.argv[1], chosen)
