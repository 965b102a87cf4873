#!/usr/bin/env python3
"""Regenerates docs/results.md: every measured figure of the README and the docs.

    python3 scripts/results.py              # build the release binary, run everything
    python3 scripts/results.py --list       # the sections
    python3 scripts/results.py --only NAME  # print one section instead of writing the file
    python3 scripts/results.py --only map_families --families rows/small,nominal
                                            # the map families section on some folders only

It builds (or reuses) target/release/oprc, runs the batches in a temporary folder, writes
docs/results.md, the figure column of the README's policies table and the README's picture
(docs/images/). Each section is a function taking a `Context` and returning Markdown; to add
one, write the function and put it in SECTIONS. A hand-kept docs/experiments.md, if there is
one, is appended verbatim. Standard library only.
"""

import argparse
import json
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
NOMINAL = "environments/oprc_env/nominal"
DROPOUT = 0.0005
# With dropout every seed draws other failure times; without, the policies are deterministic
# (random draws from its seed, but never finishes), so one seed says it all.
DROPOUT_SEEDS = "0..8"
POLICIES = ["random", "lsp", "hsfp", "stc", "mstc", "mfc", "online", "adaptive"]
# The benchmark suite of map families (scripts/make_suite.sh), and the policies issue 14
# compares on it: online against each baseline.
SUITE = "environments/suite"
BASELINES = ["lsp", "hsfp", "stc", "mstc", "mfc"]
# Lsp with one drone takes over a million steps on the largest suite maps.
SUITE_TIME_LIMIT = 5_000_000
DRONES = [1, 3, 8]
# One drone is left out of the map families section: online's planning on the large building
# maps with one drone ran for over 20 minutes of CPU without finishing (issue 14, point 4).
FAMILY_DRONES = [3, 8]
README_TABLE = "policies"


class Context:
    """The binary, a scratch folder and cached batches."""

    def __init__(self, work, families=None):
        self.work = work
        # The suite folders (families, or FAMILY/SIZE) and `nominal` the map families section
        # covers; None: every family and the nominal maps.
        self.families = families
        self.oprc_path = os.path.join(ROOT, "target", "release", "oprc")
        self.batches = {}
        self.replay_folders = {}
        self.figures = {}  # what the README takes: policy -> its 3-drone nominal cell

    def oprc(self, *args, cwd=None):
        """Runs oprc; returns its stdout. Fails the whole script on a non-zero exit."""
        done = subprocess.run(
            [self.oprc_path, *map(str, args)],
            cwd=cwd or ROOT,
            capture_output=True,
            text=True,
        )
        if done.returncode != 0:
            sys.exit(f"oprc {' '.join(map(str, args))} failed:\n{done.stderr}")
        return done.stdout

    def batch(self, maps, policy, drones, dropout=0.0, seeds="0..1", params=(),
              persistent=False, replays=False, time_limit=None):
        """The result lines (dicts) of one batch, run once per distinct setting."""
        key = (maps, policy, drones, dropout, seeds, tuple(params), persistent, replays)
        key += (time_limit,) if time_limit else ()
        if key not in self.batches:
            name = f"batch-{len(self.batches)}"
            out = os.path.join(self.work, name + ".jsonl")
            args = ["batch", maps, "--policy", policy, "--drones", drones,
                    "--dropout", dropout, "--seeds", seeds, "--out", out]
            if time_limit:
                args += ["--time-limit", time_limit]
            for p in params:
                args += ["--param", p]
            if persistent:
                args.append("--persistent")
            if replays:
                self.replay_folders[key] = os.path.join(self.work, name + "-replays")
                args += ["--replays", self.replay_folders[key]]
            self.oprc(*args)
            with open(out) as f:
                self.batches[key] = [json.loads(line) for line in f]
        return self.batches[key]

    def nominal(self, policy, drones, dropout=0.0, params=()):
        """A batch on the nominal maps; `online`'s keep their replays (`nominal_replays`)."""
        seeds = DROPOUT_SEEDS if dropout else "0..1"
        return self.batch(NOMINAL, policy, drones, dropout, seeds, params,
                          persistent=policy == "adaptive", replays=policy == "online")

    def nominal_replays(self, drones, dropout=0.0):
        """The folder of the replays of `online` on the nominal maps."""
        self.nominal("online", drones, dropout)
        seeds = DROPOUT_SEEDS if dropout else "0..1"
        return self.replay_folders[(NOMINAL, "online", drones, dropout, seeds, (), False, True)]


def mean(values):
    values = list(values)
    return statistics.mean(values) if values else None


def completed(lines):
    return [l for l in lines if l["completed"]]


def valid(lines):
    """Lines of scenarios that ran: an invalid map (testMixed6) is not the policy's doing."""
    return [l for l in lines if l["lower_bound"] is not None]


def cell(lines):
    """`mean time (mean time / bound)`, and how many completed when not all did."""
    ran, done = valid(lines), completed(lines)
    if not done:
        return f"0/{len(ran)} completed"
    text = (f"{mean(l['time'] for l in done):.1f} "
            f"({mean(l['time'] / l['lower_bound'] for l in done):.2f})")
    if len(done) < len(ran):
        text += f", {len(done)}/{len(ran)} completed"
    return text


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(map(str, row)) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def code(text):
    return "```text\n" + text.rstrip("\n") + "\n```\n"


# ---- sections -------------------------------------------------------------------------------

def thesis_figures(ctx):
    """The thesis's examples: one drone, default start."""
    rows = []
    for name, what in [("4.env", "3 × 3, Close centre (figure 3.1)"),
                       ("11.env", "1 × 7 strip (figure 3.5)"),
                       ("13.env", "section 3.1.4, first map"),
                       ("14.env", "section 3.1.4, second map")]:
        path = f"environments/oprc_env/examples/{name}"
        run = {p: json.loads(ctx.oprc("run", path, "--policy", p, "--json"))["time"]
               for p in ["lsp", "hsfp", "online"]}
        bound = json.loads(ctx.oprc("bound", path, "--exact", "--json"))
        exact = bound["exact"]
        rows.append([f"`{name}`", what, run["lsp"], run["hsfp"], run["online"],
                     f"{exact['time']} (`{exact['script']}`)", bound["lower_bound"]["value"]])
    return ("## The thesis's examples\n\n"
            "One drone from the default start on oprc_env's example maps "
            "(`environments/oprc_env/examples/`): `oprc run MAP --policy P --json` and "
            "`oprc bound MAP --exact --json`. The thesis gives 80 and 34 on `4.env`, 60 and 130 "
            "on `11.env`, and the optima 24, 10 and 24.\n\n"
            + table(["map", "what", "lsp", "hsfp", "online", "exact optimum", "lower bound"], rows))


def nominal_maps(ctx):
    """Every policy on the nominal maps: the README's figures."""
    rows = []
    for policy in POLICIES:
        row = [f"`{policy}`"]
        for dropout in [0.0, DROPOUT]:
            for n in DRONES:
                row.append(cell(ctx.nominal(policy, n, dropout)))
        ctx.figures[policy] = row[2]
        rows.append(row)
    head = ["policy"] + [f"{n} drone{'s' if n > 1 else ''}" for n in DRONES]
    head += [f"{n}, p = {DROPOUT}" for n in DRONES]
    return ("## Nominal maps\n\n"
            f"The 100 maps of `{NOMINAL}` (oprc_env's nominal mixture: 30 % Bernoulli 80 % "
            "Close, 30 % Bernoulli 20 % Close, 40 % clustered; one of them, `testMixed6.env`, "
            "is disconnected and refused, so 99 count). Each cell: mean coverage time over the "
            "completed scenarios, and in brackets the mean of coverage time / lower bound. "
            f"Without dropout seed 0 (`oprc batch {NOMINAL} --policy P --drones N`); with "
            f"dropout {DROPOUT} per step, `--dropout {DROPOUT} --seeds {DROPOUT_SEEDS}` (seeds 0 "
            f"to {int(DROPOUT_SEEDS.split('..')[1]) - 1}: every seed draws other failure times). "
            "`adaptive` is flown as "
            "one persistent sequence per seed (`--persistent`), learning as it goes. The "
            "README's policies table takes the 3-drone column without dropout.\n\n"
            + table(head, rows))


def spanning_tree_at_high(ctx):
    """The spanning-tree family with `altitude=high`."""
    rows = []
    for policy in ["stc", "mstc", "mfc"]:
        rows.append([f"`{policy}`"] + [cell(ctx.nominal(policy, 3, 0.0, params))
                                       for params in [(), ("altitude=high",)]])
    return ("## The spanning-tree family at High\n\n"
            "The 99 valid nominal maps, 3 drones, no dropout: covering at Low (the default) "
            "against `--param altitude=high` (3 × 3 squares flown at High, then the Close cells "
            "visited at Low).\n\n"
            + table(["policy", "altitude low", "altitude high"], rows))


def lower_bound(ctx):
    """The bound's two parts over the nominal maps."""
    maps = sorted(f for f in os.listdir(os.path.join(ROOT, NOMINAL)) if f.endswith(".env"))
    rows = []
    for n in DRONES:
        parts = []
        for name in maps:
            path = os.path.join(NOMINAL, name)
            if name == "testMixed6.env":
                continue  # disconnected: refused
            parts.append(json.loads(ctx.oprc("bound", path, "--drones", n, "--json"))["lower_bound"])
        rows.append([n] + [f"{mean(p[k] for p in parts):.1f}" for k in ["distance", "work", "value"]])
    return ("## The lower bound\n\n"
            "Mean over the 99 valid nominal maps of the two parts of the bound and of the bound "
            "itself, the larger of the two per map (`oprc bound MAP --drones N --json`).\n\n"
            + table(["drones", "distance", "work", "bound"], rows))


def dropout_reference(ctx):
    """How much of online's slow-down under dropout any policy would suffer."""
    out = []
    for n in [3, 8]:
        base = ctx.nominal("online", n)
        drop = ctx.nominal("online", n, DROPOUT)
        paths = []
        for name, lines in [("base", base), ("drop", drop)]:
            path = os.path.join(ctx.work, f"reference-{name}-{n}.jsonl")
            with open(path, "w") as f:
                f.writelines(json.dumps(l) + "\n" for l in lines)
            paths.append(path)
        report = subprocess.run(
            [sys.executable, os.path.join(ROOT, "examples/python/dropout_reference.py"), *paths],
            capture_output=True, text=True, check=True).stdout
        out.append(f"{n} drones:\n\n" + code(report))
    return ("## Dropout: the drones lost, not the policy\n\n"
            f"`examples/python/dropout_reference.py BASE.jsonl DROP.jsonl` on `online` over the "
            f"nominal maps, without dropout and with p = {DROPOUT} (seeds {DROPOUT_SEEDS}, "
            "with `--replays`). Next to the dropout mean it gives the time of a perfect policy "
            "that does the no-dropout run's drone-steps without a wasted step, handing work "
            "over the instant a drone fails (from each replay's failure times); that perfect "
            "policy's time expected over the failure process itself (exact, not sampled); and "
            "the same for a perfect policy that would finish at the lower bound on every map.\n\n"
            + "\n".join(out))


def high_scan_headroom(ctx):
    """What a better High scan could give online."""
    folder = ctx.nominal_replays(3)
    report = subprocess.run(
        [sys.executable, os.path.join(ROOT, "examples/python/high_scan_headroom.py"), folder,
         "2.8", "3.14"], capture_output=True, text=True, check=True).stdout
    return ("## High-scan headroom\n\n"
            "`examples/python/high_scan_headroom.py REPLAYS 2.8 3.14` on `online`, 3 drones, the "
            "nominal maps without dropout: the drone-steps spent in High moves, the cells they "
            "revealed, and the mean coverage time had every High move cost 2.8 steps per cell "
            "revealed (a diagonal step seeing five new cells, the floor) or 3.14, the rest of "
            "the flight unchanged.\n\n" + code(report))


def adaptive_learning(ctx):
    """adaptive against its fixed arms on datasets of one density and on a switch."""
    specs = {"p01": 0.1, "p08": 0.8}
    for name, p in specs.items():
        folder = os.path.join(ctx.work, name)
        if not os.path.isdir(folder):
            spec = os.path.join(ctx.work, name + ".json")
            with open(spec, "w") as f:
                json.dump({"bernoulli": {"close_probability": p, "width": 30, "height": 30}}, f)
            ctx.oprc("generate", "--spec", spec, "--count", 60, "--seed", 6, "--out", folder)
    switch = os.path.join(ctx.work, "switch")
    if not os.path.isdir(switch):
        os.makedirs(switch)
        for i in range(60):
            source = "p01" if i < 30 else "p08"
            shutil.copy(os.path.join(ctx.work, source, f"map-{i:04d}.env"),
                        os.path.join(switch, f"{i:02d}-{source}.env"))
    arms = [("adaptive", ()), ("online", ()), ("online", ("close_percent=30",)),
            ("online", ("close_percent=70",)), ("lsp", ()), ("hsfp", ())]

    def scenario_means(folder, policy, params, dropout, seeds, first, last):
        lines = ctx.batch(os.path.join(ctx.work, folder), policy, 3, dropout, seeds, params,
                          persistent=policy == "adaptive")
        index = {f: i + 1 for i, f in enumerate(sorted(os.listdir(os.path.join(ctx.work, folder))))}
        chosen = [l["time"] for l in lines
                  if l["completed"] and first <= index[os.path.basename(l["env"])] <= last]
        return f"{mean(chosen):.1f}"

    rows = []
    for policy, params in arms:
        label = f"`{policy}`" + "".join(f" {p}" for p in params)
        rows.append([label,
                     scenario_means("p08", policy, params, 0.0, "0..1", 21, 60),
                     scenario_means("p01", policy, params, 0.0, "0..1", 21, 60),
                     scenario_means("switch", policy, params, 0.0, "0..1", 51, 60),
                     scenario_means("p08", policy, params, DROPOUT, "0..4", 21, 60),
                     scenario_means("p01", policy, params, DROPOUT, "0..4", 21, 60)])
    nominal = {p: ctx.nominal(p, 3) for p in ["adaptive", "online"]}
    names = sorted(f for f in os.listdir(os.path.join(ROOT, NOMINAL)) if f.endswith(".env"))
    order = {f: i + 1 for i, f in enumerate(names)}
    late = {p: mean(l["time"] for l in lines if l["completed"]
                    and order[os.path.basename(l["env"])] >= 21)
            for p, lines in nominal.items()}
    return ("## Learning across scenarios: `adaptive`\n\n"
            "Datasets of 60 Bernoulli maps, 30 × 30 (`{\"bernoulli\": {\"close_probability\": P, "
            "\"width\": 30, \"height\": 30}}`, `oprc generate --count 60 --seed 6`), 3 drones; "
            "`switch` is the first 30 maps of p = 0.1 followed by the last 30 of p = 0.8. "
            "`adaptive` is flown as one persistent sequence (`oprc batch DIR --policy adaptive "
            "--persistent`), the others as plain batches on the same folders. Each cell is the "
            "mean coverage time over the scenarios named, after the bandit has had time to "
            "learn: 21 to 60, or 51 to 60 of the switch (the 20 maps after it).\n\n"
            + table(["policy", "p = 0.8, 21–60", "p = 0.1, 21–60", "switch, 51–60",
                     f"p = 0.8, dropout {DROPOUT}, seeds 0..4", f"p = 0.1, dropout {DROPOUT}, seeds 0..4"],
                    rows)
            + f"\nOn the nominal maps (3 drones, no dropout), scenarios 21 to 99 in name order: "
            f"`adaptive` {late['adaptive']:.1f}, `online` {late['online']:.1f}.\n")


def external_policy_speed(ctx):
    """Decisions per second through the JSON Lines protocol."""
    rows = []
    for n in [1, 4]:
        rates = []
        for _ in range(5):
            line = json.loads(ctx.oprc("run", f"{NOMINAL}/testMixed1.env", "--policy",
                                       "cmd:python3 examples/python/sweep.py", "-d", n, "--json"))
            rates.append(line["decisions"] / line["wall_ms"] * 1000)
        rows.append([n, f"{statistics.median(rates):.0f}", f"{min(rates):.0f}–{max(rates):.0f}"])
    return ("## External policies: protocol speed\n\n"
            "`examples/python/sweep.py` through the protocol on `nominal/testMixed1.env` (1276 "
            "cells): decisions per second of wall time, 5 runs of `oprc run MAP --policy "
            "\"cmd:python3 examples/python/sweep.py\" -d N --json`. Most of the time is Python's "
            "own work and the JSON of the map each decision carries.\n\n"
            + table(["drones", "decisions / s, median", "range"], rows))


def replay_sizes(ctx):
    """How much annotations add to a replay."""
    rows = []
    for policy in ["mstc", "stc", "online"]:
        sizes = []
        for extra in [[], ["--annotations"]]:
            path = os.path.join(ctx.work, f"size-{policy}-{len(extra)}.json")
            ctx.oprc("run", f"{NOMINAL}/testMixed1.env", "--policy", policy, "--drones", 3,
                     "--replay", path, *extra)
            sizes.append(os.path.getsize(path))
        rows.append([f"`{policy}`", f"{sizes[0] / 1000:.0f} KB", f"{sizes[1] / 1000:.0f} KB"])
    return ("## Replay sizes\n\n"
            "`oprc run nominal/testMixed1.env --policy P --drones 3 --replay R.json`, without and "
            "with `--annotations`.\n\n"
            + table(["policy", "replay", "with annotations"], rows))


def map_families(ctx):
    """Every policy on each family of the benchmark suite; online against the best baseline."""
    families = sorted(os.listdir(os.path.join(ROOT, SUITE))) + ["nominal"]
    if ctx.families is not None:
        families = ctx.families
    policies = ["online"] + BASELINES

    def lines(family, policy, n):
        if family == "nominal":
            return ctx.nominal(policy, n)
        return ctx.batch(f"{SUITE}/{family}", policy, n, time_limit=SUITE_TIME_LIMIT)

    tables = []
    for family in families:
        rows = [[f"`{p}`"] + [cell(lines(family, p, n)) for n in FAMILY_DRONES]
                for p in policies]
        maps = len(valid(lines(family, "online", FAMILY_DRONES[0])))
        tables.append(f"### {family} ({maps} maps)\n\n"
                      + table(["policy"] + [f"{n} drones" for n in FAMILY_DRONES],
                              rows))
    worst = []
    for n in [3, 8]:
        ratios = []
        for family in families:
            by_map = {}
            for p in policies:
                for l in completed(lines(family, p, n)):
                    by_map.setdefault(l["env"], {})[p] = l["time"]
            for env, times in by_map.items():
                best = min(((times[p], p) for p in BASELINES if p in times), default=None)
                if best is None:
                    continue  # no baseline completed: nothing to compare with
                online = times.get("online")
                ratio = online / best[0] if online else float("inf")
                ratios.append((ratio, env, online, best))
        ratios.sort(reverse=True)
        behind = sum(1 for r in ratios if r[0] > 1.05)
        rows = [[f"`{env}`", online or "incomplete", f"{p} {t}", f"{ratio:.3f}"]
                for ratio, env, online, (t, p) in ratios[:10]]
        worst.append(f"{n} drones: online takes over 1.05 × the best baseline on {behind} of "
                     f"{len(ratios)} maps; the ten worst:\n\n"
                     + table(["map", "online", "best baseline", "online / best"], rows))
    return ("## Map families\n\n"
            f"Every family of the benchmark suite (`{SUITE}/FAMILY/`, made by "
            "`scripts/make_suite.sh` from `environments/specs/suite/`) and the nominal maps, no "
            f"dropout, seed 0, `oprc batch {SUITE}/FAMILY --policy P --drones N --time-limit "
            f"{SUITE_TIME_LIMIT}`, 3 and 8 drones (one drone is not measured: `online`'s "
            "planning with one drone on the large building maps is too slow for this script, "
            "see issue 14). Each cell: mean coverage time over the completed scenarios, "
            "and in brackets the mean of coverage time / lower bound. Then, with 3 and 8 drones, "
            "the maps where `online` is furthest behind the best of `lsp`, `hsfp`, `stc`, `mstc` "
            "and `mfc` (issue 14 asks for at most 1.05 ×; the ignored test "
            "`families::online_is_never_behind_a_baseline` checks it).\n\n"
            + "\n".join(tables) + "\n" + "\n".join(worst))


def readme_block(name):
    """The commands of the README's block tagged `sh NAME`, without comments."""
    with open(os.path.join(ROOT, "README.md")) as f:
        text = f.read()
    found = re.search(rf"```sh {name}\n(.*?)```", text, re.S)
    if not found:
        sys.exit(f"README.md has no block tagged `sh {name}`")
    lines = [l.split("#")[0].strip() for l in found.group(1).splitlines()]
    return [l for l in lines if l]


def folder_size(path):
    if os.path.isfile(path):
        return os.path.getsize(path)
    return sum(os.path.getsize(os.path.join(d, f)) for d, _, fs in os.walk(path) for f in fs)


def quick_start(ctx):
    """The README's quick start, run as written: time and what each command makes."""
    here = os.path.join(ctx.work, "quick-start")
    os.makedirs(here)
    os.symlink(os.path.join(ROOT, "environments"), os.path.join(here, "environments"))
    env = dict(os.environ, PATH=os.path.dirname(ctx.oprc_path) + os.pathsep + os.environ["PATH"])
    rows = []
    for command in readme_block("quick-start"):
        before = set(os.listdir(here))
        usage = os.times()
        clock = time.monotonic()
        subprocess.run(command, shell=True, cwd=here, env=env, check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        wall = time.monotonic() - clock
        after = os.times()
        cpu = (after.children_user - usage.children_user) + (after.children_system - usage.children_system)
        made = sorted(set(os.listdir(here)) - before)
        what = ", ".join(f"`{m}` {folder_size(os.path.join(here, m)) / 1e6:.2f} MB" for m in made)
        rows.append([f"`{command}`", f"{wall:.2f}", f"{cpu:.2f}", what or "—"])
    return ("## Quick start\n\n"
            "The README's quick start, run as written in an empty folder (with `environments/` "
            "beside it): wall and CPU time (user + system) of each command, and what it wrote.\n\n"
            + table(["command", "wall s", "CPU s", "wrote"], rows))


PICTURE = [
    "oprc run environments/oprc_env/nominal/testMixed5.env --policy online --drones 3 "
    "--annotations --replay picture.json",
    "oprc export picture.json --out picture --from 1800 --to 1800 --annotations "
    "--width 960 --height 540",
]


def picture(ctx):
    """The README's picture, drawn by oprc export."""
    commands = PICTURE
    here = os.path.join(ctx.work, "picture")
    os.makedirs(here)
    os.symlink(os.path.join(ROOT, "environments"), os.path.join(here, "environments"))
    env = dict(os.environ, PATH=os.path.dirname(ctx.oprc_path) + os.pathsep + os.environ["PATH"])
    for command in commands:
        subprocess.run(command, shell=True, cwd=here, env=env, check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    frames = sorted(f for f in os.listdir(os.path.join(here, "picture")) if f.endswith(".png"))
    target = os.path.join(ROOT, "docs", "images", "online-3-drones.png")
    os.makedirs(os.path.dirname(target), exist_ok=True)
    shutil.copy(os.path.join(here, "picture", frames[-1]), target)
    return ("## The README's picture\n\n"
            "`docs/images/online-3-drones.png` is the last frame these commands write:\n\n"
            + code("\n".join(commands)))


SECTIONS = [thesis_figures, nominal_maps, spanning_tree_at_high, lower_bound, dropout_reference,
            high_scan_headroom, adaptive_learning, external_policy_speed, replay_sizes,
            map_families, quick_start, picture]


def machine():
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            names = [l.split(":", 1)[1].strip() for l in f if l.startswith("model name")]
        if names:
            cpu = names[0]
    except OSError:
        pass
    memory = ""
    try:
        with open("/proc/meminfo") as f:
            kb = int(next(l for l in f if l.startswith("MemTotal")).split()[1])
        memory = f", {kb / 2**20:.0f} GiB"
    except (OSError, StopIteration, ValueError):
        pass
    return f"{platform.system()} {platform.release()}, {os.cpu_count()} cores ({cpu}){memory}"


def commit():
    done = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                          capture_output=True, text=True)
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT,
                           capture_output=True, text=True).stdout.strip()
    return done.stdout.strip() + (" with local changes" if dirty else "") if done.returncode == 0 else "unknown"


def update_readme(figures):
    """Writes each policy's figure into the last column of the README's policies table."""
    path = os.path.join(ROOT, "README.md")
    with open(path) as f:
        text = f.read()
    start = text.index(f"<!-- {README_TABLE}: begin")
    end = text.index(f"<!-- {README_TABLE}: end -->")
    rows = text[start:end].split("\n")
    for i, row in enumerate(rows):
        found = re.match(r"\| `([a-z]+)` \|", row)
        if found and found.group(1) in figures:
            cells = row.split(" | ")
            cells[-1] = figures[found.group(1)] + " |"
            rows[i] = " | ".join(cells)
    with open(path, "w") as f:
        f.write(text[:start] + "\n".join(rows) + text[end:])


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--list", action="store_true", help="list the sections")
    parser.add_argument("--only", metavar="NAME", help="print one section to stdout")
    parser.add_argument("--families", metavar="LIST",
                        help="the map families section on these comma-separated folders of "
                             f"{SUITE} (FAMILY or FAMILY/SIZE) and `nominal` only; with --only")
    args = parser.parse_args()
    families = None
    if args.families is not None:
        if not args.only:
            sys.exit("--families needs --only (a partial section must not go into docs/results.md)")
        families = [f for f in args.families.split(",") if f]
        for f in families:
            if f != "nominal" and not os.path.isdir(os.path.join(ROOT, SUITE, f)):
                sys.exit(f"no folder {SUITE}/{f} (--families takes FAMILY or FAMILY/SIZE, or nominal)")
    if args.list:
        for section in SECTIONS:
            print(f"{section.__name__:24} {section.__doc__}")
        return
    chosen = [s for s in SECTIONS if args.only in (None, s.__name__)]
    if not chosen:
        sys.exit(f"no section {args.only} (see --list)")
    subprocess.run(["cargo", "build", "--release", "--quiet"], cwd=ROOT, check=True)
    started, cpu_before, load = time.monotonic(), os.times(), os.getloadavg()[0]
    with tempfile.TemporaryDirectory(prefix="oprc-results-") as work:
        ctx = Context(work, families)
        parts = []
        for section in chosen:
            clock = time.monotonic()
            parts.append(section(ctx))
            print(f"{section.__name__}: {time.monotonic() - clock:.1f} s", file=sys.stderr)
    took = time.monotonic() - started
    cpu_after = os.times()
    cpu = sum(getattr(cpu_after, f) - getattr(cpu_before, f)
              for f in ["user", "system", "children_user", "children_system"])
    if args.only:
        print("\n".join(parts))
        return
    head = ("# Measured results\n\n"
            "Written by `python3 scripts/results.py`; do not edit by hand, run the script again. "
            f"This run: commit {commit()}, release build, on {machine()}, "
            f"{time.strftime('%Y-%m-%d')}; the script took {took / 60:.1f} minutes "
            f"({cpu / 60:.1f} minutes of CPU; load average {load:.1f} when it started). Wall and CPU "
            "times depend on the machine and on what else it was doing; every other figure is "
            "the same on every machine.\n")
    extra = os.path.join(ROOT, "docs", "experiments.md")
    if os.path.exists(extra):
        with open(extra) as f:
            parts.append(f.read())
    with open(os.path.join(ROOT, "docs", "results.md"), "w") as f:
        f.write(head + "\n" + "\n".join(parts))
    update_readme(ctx.figures)
    print(f"wrote docs/results.md in {took:.0f} s", file=sys.stderr)


if __name__ == "__main__":
    main()
