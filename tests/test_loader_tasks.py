"""The loader's tasks: specs from the MJCF, actions clipped or refused, and rewards that mean what they say.

dm_env's conformance mixin and a random-policy rollout run for every registered task on both models in
tests/test_suite.py (parametrised over ``suite.ALL_TASKS``, which lists the loader's).
"""

from dataclasses import replace

import numpy as np
import pytest

from bondbench.compare import suite
from bondbench.compare.loader import runs, tasks
from bondbench.compare.registry import builtin
from bondbench.mjcf.files import numeric
from bondbench.mjcf.loader.names import INPUTS, SIGNALS

UNITS = {s.name: s.unit for s in SIGNALS}


def test_loader_tasks_are_registered():
    assert {("loader", "drive_path"), ("loader", "dig_and_dump")} <= set(suite.ALL_TASKS)


@pytest.mark.parametrize("task", ["drive_path", "dig_and_dump"])
def test_specs_come_from_the_mjcf(task):
    env = suite.load("loader", task)
    spec = env.action_spec()
    model = runs.full_loader().model
    limit = model.joint("artic").range[1] / numeric(model, "steer_gain", "loader")
    names = [entry.split(" [")[0] for entry in spec.name.split("\t")]
    assert names == (["steer", "speed"] if task == "drive_path" else list(INPUTS))
    assert spec.minimum[0] == -limit and spec.maximum[0] == limit
    assert spec.name.startswith("steer [rad]\tspeed [m/s]")
    for name, s in env.observation_spec().items():
        assert s.name == f"{name} [{UNITS[name]}]"
    assert env.task.period == model.opt.timestep


def test_out_of_range_actions_are_clipped_and_bad_ones_refused():
    far, edge = suite.load("loader", "dig_and_dump"), suite.load("loader", "dig_and_dump")
    far.reset(), edge.reset()
    high = edge.action_spec().maximum
    for _ in range(40):
        a, b = far.step(high * 3.0), edge.step(high)
    assert a.observation == b.observation and b.observation["x"] > 0.0
    with pytest.raises(ValueError, match="shape"):
        far.step(np.zeros(3))
    with pytest.raises(ValueError, match="not finite"):
        far.step(np.full(5, np.nan))


def test_drive_path_rewards_following_the_reference():
    """The reference's own levers score close to 1 a step; standing still falls behind it."""
    scenario = builtin()[tasks.PATH_SCENARIO]
    follow, stay = suite.load("loader", "drive_path"), suite.load("loader", "drive_path")
    follow.reset(), stay.reset()
    period, steps = follow.task.period, 1600  # 4 s: the machine is up to speed and articulating
    levers = runs.inputs(scenario)(np.arange(steps) * period)
    got = {"follow": [], "stay": []}
    for k in range(steps):
        got["follow"].append(follow.step([levers["steer"][k], levers["speed"][k]]).reward)
        got["stay"].append(stay.step([0.0, 0.0]).reward)
    assert min(got["follow"]) > 0.99
    assert got["stay"][-1] < 0.5 < got["stay"][0]


def _cycle_rewards(scenario) -> np.ndarray:
    """dig_and_dump's reward along the reduced batch run of ``scenario``, sample by sample."""
    result, _ = runs.simulate(scenario, "reduced")
    reward = tasks.dig_and_dump().reward
    return np.array([reward({k: float(v[i]) for k, v in result.signals.items()}) for i in range(len(result.t))])


def test_dig_and_dump_counts_the_reference_delivery_and_not_an_early_one():
    scenario = builtin()[tasks.CYCLE_SCENARIO]
    rewards = _cycle_rewards(scenario)
    t = np.arange(len(rewards)) / scenario.sample_rate
    unload = scenario.options.unload_time
    assert rewards[t < unload].max() == 0.0
    assert rewards[t > unload + 1.0].min() == 1.0  # delivered within a second of the release, kept since
    early = replace(scenario, options=replace(scenario.options, unload_time=2.0))  # released on the way in
    assert _cycle_rewards(early).max() == 0.0


def test_dig_and_dump_reward_starts_again_with_an_episode():
    reward = tasks.dig_and_dump().reward
    result, _ = runs.simulate(builtin()[tasks.CYCLE_SCENARIO], "reduced")
    samples = [{k: float(v[i]) for k, v in result.signals.items()} for i in range(len(result.t))]
    assert [reward(s) for s in samples][-1] == 1.0  # delivered, and kept to the end
    assert reward({**samples[0], "t": 0.0025}) == 0.0  # time went back: a new episode, the payload held
