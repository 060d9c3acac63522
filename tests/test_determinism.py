"""Runs do not depend on the process: the generated bond-graph code (and so every number) is the same whatever
Python's string-hash seed (set iteration order) is."""

import os
import subprocess
import sys

SOURCE = """
from bondbench.compare.registry import builtin
from bondbench.compare.loader import runs
scenario = builtin()["loader_bump_rear_left"]
print(runs.reduced_loader(None, runs.bumps(scenario), "extended").system.source)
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
