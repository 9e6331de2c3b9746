"""SharedMemoryVecEnv against SB3's DummyVecEnv: the same envs, the same seeds and actions, the
same observations, rewards, dones and infos; calls routed to the env they name."""

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.vec_env import DummyVecEnv

import dt_drake.envs  # noqa: F401  (registers the ids)
from dt_drake.envs.shm_vec_env import SharedMemoryVecEnv


def _cartpole():
    return gym.make("CartPole-v1")


def _gap_env():
    import dt_drake.envs  # noqa: F401  (a fresh worker registers the ids)

    return gym.make("dt_drake/GapCrossing-v0", scenario__plant_config__time_step=0.005)


def _rollout(vec, actions):
    vec.seed(7)
    out = [vec.reset()]
    for a in actions:
        out.append(vec.step(a))
    return out


def _same(ours, theirs):
    assert np.array_equal(ours[0], theirs[0])
    for (o1, r1, d1, i1), (o2, r2, d2, i2) in zip(ours[1:], theirs[1:]):
        assert np.array_equal(o1, o2)
        assert np.array_equal(r1, r2)
        assert np.array_equal(d1, d2)
        assert len(i1) == len(i2)
        for a, b in zip(i1, i2):
            assert a.keys() == b.keys()
            if "terminal_observation" in a:
                assert np.array_equal(a["terminal_observation"], b["terminal_observation"])


@pytest.mark.parametrize("processes", [1, 2, 3])
def test_matches_dummy_vec_env_with_auto_resets(processes):
    rng = np.random.default_rng(0)
    actions = [rng.integers(0, 2, size=5) for _ in range(120)]  # CartPole falls: resets
    ours_vec = SharedMemoryVecEnv([_cartpole] * 5, processes=processes)
    try:
        ours = _rollout(ours_vec, actions)
    finally:
        ours_vec.close()
    theirs = _rollout(DummyVecEnv([_cartpole] * 5), actions)
    _same(ours, theirs)
    assert sum(d.sum() for _, _, d, _ in ours[1:]) >= 5  # the auto-reset path ran


def test_gap_env_matches_dummy_vec_env():
    """Our env (Drake Simulators in two processes): bit-identical to stepping it in-process."""
    rng = np.random.default_rng(1)
    actions = [rng.uniform(-1, 1, size=(3, 12)).astype(np.float32) for _ in range(40)]
    ours_vec = SharedMemoryVecEnv([_gap_env] * 3, processes=2)
    try:
        ours = _rollout(ours_vec, actions)
        assert ours_vec.get_attr("_flat") == [False] * 3
    finally:
        ours_vec.close()
    _same(ours, _rollout(DummyVecEnv([_gap_env] * 3), actions))


def test_calls_reach_the_envs_they_name():
    vec = SharedMemoryVecEnv([_cartpole] * 4, processes=2)  # envs 0-1 here, 2-3 in a worker
    try:
        vec.set_attr("tag", "x", indices=[1, 3])
        assert vec.get_attr("tag", indices=[3, 1]) == ["x", "x"]
        assert vec.has_attr("tag") is False  # envs 0 and 2 have none
        assert vec.env_method("get_wrapper_attr", "tag", indices=[1, 3]) == ["x", "x"]
        assert vec.env_is_wrapped(gym.wrappers.TimeLimit) == [True] * 4
        assert len(vec.get_attr("spec")) == 4
    finally:
        vec.close()
    assert vec.closed


def test_a_failing_worker_call_raises_its_error_naming_the_worker():
    vec = SharedMemoryVecEnv([_cartpole] * 2, processes=2)
    try:
        with pytest.raises(AttributeError, match="no_such_method") as raised:
            vec.env_method("no_such_method", indices=[1])
        assert "SharedMemoryVecEnv worker 1 (envs (1, 2))" in "".join(raised.value.__notes__)
        # The worker survives its error and keeps stepping.
        vec.reset()
        obs, _, _, _ = vec.step(np.array([0, 1]))
        assert obs.shape == (2, 4)
    finally:
        vec.close()


def test_an_env_that_cannot_be_built_is_reported():
    def broken():
        raise ValueError("no such terrain")

    with pytest.raises(ValueError, match="no such terrain"):
        SharedMemoryVecEnv([_cartpole, broken], processes=2)


def test_dict_spaces_are_refused_by_name():
    def dict_env():
        env = gym.make("CartPole-v1")
        env.observation_space = gym.spaces.Dict({"x": env.observation_space})
        return env

    with pytest.raises(TypeError, match="observation space must be an array space"):
        SharedMemoryVecEnv([dict_env, dict_env], processes=1)


TERM_SCRIPT = """
import os, signal, sys, time
from multiprocessing import forkserver
import gymnasium as gym
import numpy as np
from dt_drake.envs.shm_vec_env import SharedMemoryVecEnv

def cartpole():
    return gym.make("CartPole-v1")

if __name__ == "__main__":
    vec = SharedMemoryVecEnv([cartpole] * 2, processes=2, spin_s=0.0)  # every wait checks
    vec.reset()
    os.kill(forkserver._forkserver._forkserver_pid, signal.SIGTERM)  # as a TERM to the group
    time.sleep(0.5)
    for _ in range(20):
        vec.step(np.array([0, 1]))
    vec.close()
    print("stepped")
"""


def test_a_term_to_the_process_group_leaves_the_workers_readable(tmp_path):
    """The forkserver shares the learner's process group, and the workers' exit codes come
    through it: a TERM that reaches it (as `kill -TERM -<pgid>` does, to stop a run) must not
    make the learner read its live workers as dead (exit code 255)."""
    import subprocess
    import sys

    script = tmp_path / "term.py"
    script.write_text(TERM_SCRIPT)
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip() == "stepped"


def test_blocks_built_by_their_own_factories_step_as_one_vec_env():
    """block_sizes (the batched engine's layout): one VecEnv factory per process; the result
    steps as a DummyVecEnv of the same envs."""
    import functools

    blocks = [functools.partial(DummyVecEnv, [_cartpole] * 2),
              functools.partial(DummyVecEnv, [_cartpole] * 3)]
    rng = np.random.default_rng(0)
    actions = [rng.integers(0, 2, 5) for _ in range(40)]
    ours = SharedMemoryVecEnv(blocks, block_sizes=[2, 3])
    try:
        assert ours.num_envs == 5
        _same(_rollout(ours, actions), _rollout(DummyVecEnv([_cartpole] * 5), actions))
    finally:
        ours.close()
    with pytest.raises(ValueError, match="block sizes"):
        SharedMemoryVecEnv(blocks, block_sizes=[2])
