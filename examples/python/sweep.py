#!/usr/bin/env python3
"""A Low sweep for oprc, as an external policy (docs/external-policy.md). Standard library only.

Run it through the simulator:

    oprc run environments/oprc_env/examples/lspIdeal.env --policy "cmd:python3 examples/python/sweep.py" --drones 2

Protocol: oprc writes one JSON line per decision on our stdin,

    {"t": 40, "info": "?L\\nLh", "drones": [{"id": 1, "x": 0, "y": 0, "alt": "Low", "busy": 0}]}

where `info` has one character per cell in .env layout (row k is y = k, column j is x = j):
'?' Unseen, 'h' Close seen from High but not covered, 'H' Close covered, 'L' Far covered,
' ' out of bounds; and `busy` is the steps left of the drone's action (0: it waits for a
command). We answer one line, commanding only the waiting drones:

    {"commands": [[1, {"MoveCardinal": "East"}]]}

Strategy: every drone stays Low (a Low drone covers the cell it is over, Close or Far) and
flies to the nearest cell not yet covered that no other drone is heading for, by Dijkstra
over the in-bounds cells (10 per cardinal step, 14 per diagonal, the action durations), ties
broken by the lowest y, then x. It keeps its target until the target is covered, so each
Dijkstra search usually stops a step or two away. Deterministic: the same map gives the same
moves.
"""

import heapq
import json
import sys

MOVES = [
    ((0, 1), {"MoveCardinal": "North"}),
    ((0, -1), {"MoveCardinal": "South"}),
    ((1, 0), {"MoveCardinal": "East"}),
    ((-1, 0), {"MoveCardinal": "West"}),
    ((1, 1), {"MoveIntercardinal": "NE"}),
    ((1, -1), {"MoveIntercardinal": "SE"}),
    ((-1, 1), {"MoveIntercardinal": "NW"}),
    ((-1, -1), {"MoveIntercardinal": "SW"}),
]
UNCOVERED = "?h"


def first_step(rows, start, wanted):
    """The first move of a shortest path from `start` to the nearest cell for which
    `wanted(x, y)` holds, and that cell; None when no such cell can be reached."""
    best = {start: 0}
    heap = [(0, start[1], start[0], None)]
    while heap:
        cost, y, x, move = heapq.heappop(heap)
        if cost > best.get((x, y), cost):
            continue
        if (x, y) != start and wanted(x, y):
            return move, (x, y)
        for (dx, dy), action in MOVES:
            nx, ny = x + dx, y + dy
            if ny < 0 or ny >= len(rows) or nx < 0 or nx >= len(rows[ny]):
                continue
            if rows[ny][nx] == " ":
                continue
            step = cost + (14 if dx and dy else 10)
            if step < best.get((nx, ny), step + 1):
                best[(nx, ny)] = step
                heapq.heappush(heap, (step, ny, nx, move or action))
    return None, None


def main():
    targets = {}  # drone id -> the cell it is heading for
    for line in sys.stdin:
        message = json.loads(line)
        rows = message["info"].split("\n")
        uncovered = lambda x, y: rows[y][x] in UNCOVERED
        alive = {d["id"] for d in message["drones"]}
        targets = {d: c for d, c in targets.items() if d in alive and uncovered(*c)}
        commands = []
        for drone in message["drones"]:
            if drone["busy"] > 0:
                continue
            if drone["alt"] == "High":
                commands.append([drone["id"], {"MoveVertical": "Descend"}])
                continue
            here = (drone["x"], drone["y"])
            target = targets.get(drone["id"])
            claimed = set(targets.values()) - {target}
            if target is not None:
                move, _ = first_step(rows, here, lambda x, y: (x, y) == target)
            else:
                move, target = first_step(
                    rows, here, lambda x, y: uncovered(x, y) and (x, y) not in claimed
                )
                if move is None:  # every uncovered cell is claimed: share one
                    move, target = first_step(rows, here, uncovered)
            if move is None:
                commands.append([drone["id"], "Hover"])
            else:
                targets[drone["id"]] = target
                commands.append([drone["id"], move])
        sys.stdout.write(json.dumps({"commands": commands}) + "\n")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
