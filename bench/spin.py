"""SPIN side by side: the same initial configurations checked by SPIN (a Promela model
written by ``verify export-promela``) and by our explorer, verdicts and states compared.

Run: ``python bench/spin.py``. Needs the Debian package ``spin`` and gcc; says so and
stops where they are absent. SPIN stores labelled robots in absolute coordinates (and
its own program counters); we store anonymous robots up to translation and mirror,
and check all properties, not only P1 and permanent gathering.
"""

import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import time

from verifier.explore import explore
from verifier.models.ssync import SsyncModel
from verifier.studies.promela import parse_configuration, promela_model
from verifier.world.grid import MOVE_NAMES, parse_view_key
from verifier.world.rules import paper_table

CASES = [
    ("vertical line, 4", "0,0;0,2;0,4;0,6"),
    ("diagonal, 5", "0,0;-1,1;-2,2;-3,3;-4,4"),
    ("zig-zag, 5", "0,0;1,1;2,0;3,1;4,0"),
    ("diagonal, 6", "0,0;-1,1;-2,2;-3,3;-4,4;-5,5"),
    ("worst case, 7", "0,0;-3,1;-1,1;-2,2;-3,3;-4,4;-5,5"),
]


def spin(table, robots, workdir):
    pml = os.path.join(workdir, "model.pml")
    with open(pml, "w") as fh:
        fh.write(promela_model(table, robots))
    start = time.perf_counter()
    subprocess.run(["spin", "-a", "model.pml"], cwd=workdir, check=True, capture_output=True)
    subprocess.run(["gcc", "-O2", "-DSAFETY", "-o", "pan", "pan.c"], cwd=workdir, check=True, capture_output=True)
    out = subprocess.run(["./pan", "-m1000000"], cwd=workdir, capture_output=True, text=True).stdout
    seconds = time.perf_counter() - start
    errors = int(re.search(r"errors: (\d+)", out).group(1))
    states = int(re.search(r"(\d+) states, stored", out).group(1))
    return errors, states, seconds


def ours(table, robots):
    model = SsyncModel(table)
    start = time.perf_counter()
    state = model.canonical([(c, h, 0, 1) for c, h in robots])[0]
    graph = explore(model, [state])
    disconnected = sum(1 for i in range(len(graph.states)) if not graph.expanded[i])
    return disconnected, len(graph.states), time.perf_counter() - start


def main():
    if not shutil.which("spin") or not shutil.which("gcc"):
        print("SPIN comparison skipped: needs 'spin' (apt-get install spin) and gcc")
        return
    version = subprocess.run(["spin", "-V"], capture_output=True, text=True).stdout.strip()
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores; {version}")
    broken = paper_table()
    view = parse_view_key("100000")
    broken = broken._replace(name="only-N-moves-S", moves=tuple(MOVE_NAMES.index("S") if v == view else m
                                                                for v, m in enumerate(broken.moves)))
    print(f"{'table':<15} {'configuration':<16} {'SPIN errors':>11} {'SPIN states':>12} {'SPIN s':>7} "
          f"{'our P1 breaks':>13} {'our states':>10} {'our s':>7}")
    for table in (paper_table(), broken):
        for name, text in CASES:
            robots = parse_configuration(text)
            with tempfile.TemporaryDirectory() as tmp:
                e, s, t = spin(table, robots, tmp)
            d, s2, t2 = ours(table, robots)
            print(f"{table.name:<15} {name:<16} {e:>11} {s:>12} {t:>7.2f} {d:>13} {s2:>10} {t2:>7.3f}")
            if (e == 0) != (d == 0):
                sys.exit("verdicts differ")


if __name__ == "__main__":
    main()
