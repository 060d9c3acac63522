"""Runs do not depend on the process: the generated bond-graph code (and so every number) is the same whatever
Python's string-hash seed (set iteration order) is."""

import os
import subprocess
import sys

SOURCE = """
from bondbench.compare.registry import builtin
from bondbench.compare.loader import runs
from bondbench.reduced.bondgraph import BondGraph, System
scenario = builtin()["loader_bump_rear_left"]
print(runs.reduced_loader(None, runs.bumps(scenario), "extended").system.source)
# a resistor network with algebraic loops (the extended loader has none since its treads carry their spin inertia)
g = BondGraph("loops")
g.one("a")
g.bond(g.se("V", "volt"), "a")
g.bond("a", g.r("R1", 1.0))
for k in range(3):
    g.zero(f"b{k}")
    g.bond("a" if k == 0 else f"c{k - 1}", f"b{k}")
    g.bond(f"b{k}", g.r(f"R2_{k}", 2.0 + k))
    g.one(f"c{k}")
    g.bond(f"b{k}", f"c{k}")
    g.bond(f"c{k}", g.r(f"R3_{k}", 0.5 + k))
g.bond("c2", g.i("L", 0.5))
print(System(g).source)
"""


def _source(seed: int) -> str:
    env = {**os.environ, "PYTHONHASHSEED": str(seed)}
    return subprocess.run([sys.executable, "-c", SOURCE], env=env, capture_output=True, text=True, check=True).stdout


def test_extended_loader_code_is_the_same_under_every_hash_seed():
    # seeds 0 and 3 gave loop gains differing in the last bit (0.6185709354504659 vs ...466) when the loop-gain
    # probe drew its random point in set order
    first = _source(0)
    assert "z1 = " in first  # the graph has the algebraic loops whose gains are probed
    assert _source(3) == first
