"""A VecEnv that steps its envs in a few processes which talk through shared memory.

Why: on the 2-vCPU machines this project trains on, a blocking pipe round trip between two
processes costs 0.6-1.6 ms (measured in `docs/journal/performance-sessions.md`, session 11),
about as much as the physics of a 2.5 ms control step.  SB3's SubprocVecEnv pays it twice per env step, so one
SubprocVecEnv worker ran 194 env steps/s where the same env in-process ran 370.  Here the envs
are split into `processes` contiguous blocks: the first block runs in this (the learner's)
process, every other block in a worker process of its own.  An env step writes the actions into
shared memory and raises a flag; each worker, spinning on its flag, steps its block (an SB3
DummyVecEnv, so auto-reset, `terminal_observation` and `TimeLimit.truncated` are SB3's own),
writes observations, rewards and dones back into shared memory and its infos as one pickle, and
lowers the flag.  Meanwhile this process steps its own block and then spins on the flags.  A
worker idle for longer than `spin_s` (e.g. during the PPO update) sleeps on an Event instead.

Use one process per core: a spinning process holds its core (it yields it every few µs to
whatever else is runnable).

With `block_sizes`, each block is a VecEnv of its own built by one factory per process (the
batched engine: one `BatchedVecEnv` of N robots per process) instead of a DummyVecEnv of one
factory per env.
"""

from __future__ import annotations

import ctypes
import functools
import multiprocessing as mp
import os
import pickle
import signal
import threading
import time
import traceback
from typing import Any, Callable

import numpy as np
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv
from stable_baselines3.common.vec_env.base_vec_env import CloudpickleWrapper

# A worker's flag: what it has been asked to do, or that it has finished (IDLE) or failed.
IDLE, STEP, CALL, CLOSE, STARTING, FAILED = 0, 1, 2, 3, 4, -1
MESSAGE_BYTES = 8 << 20  # per worker: infos of a step, results of calls
# A spinning process yields its core every this many flag checks (a few µs): with another
# process runnable on the core (an evaluation beside training), pure spinning made a 2.7 ms
# round trip cost 5-8 ms more, yielding every 50 checks 0.1-0.9 ms (docs/performance.md).
SPINS_PER_YIELD = 50


class _Shared:
    """The shared buffers, as numpy views (rebuilt in each process from the raw arrays)."""

    def __init__(self, raw: dict, n_envs: int, obs_shape, obs_dtype, act_shape, act_dtype):
        self.raw = raw
        self.flags = np.frombuffer(raw["flags"], dtype=np.int64)
        self.lengths = np.frombuffer(raw["lengths"], dtype=np.int64)
        self.obs = np.frombuffer(raw["obs"], dtype=obs_dtype).reshape((n_envs, *obs_shape))
        self.actions = np.frombuffer(raw["actions"], dtype=act_dtype).reshape((n_envs, *act_shape))
        self.rewards = np.frombuffer(raw["rewards"], dtype=np.float64)
        self.dones = np.frombuffer(raw["dones"], dtype=np.bool_)
        self.messages = [np.frombuffer(m, dtype=np.uint8) for m in raw["messages"]]
        self.spec = (n_envs, obs_shape, obs_dtype, act_shape, act_dtype)

    @classmethod
    def allocate(cls, ctx, n_workers: int, n_envs: int, observation_space, action_space):
        def array(shape, dtype):
            size = int(np.prod(shape)) * np.dtype(dtype).itemsize
            return ctx.RawArray(ctypes.c_uint8, max(size, 1))

        raw = {"flags": array((n_workers,), np.int64), "lengths": array((n_workers,), np.int64),
               "obs": array((n_envs, *observation_space.shape), observation_space.dtype),
               "actions": array((n_envs, *action_space.shape), action_space.dtype),
               "rewards": array((n_envs,), np.float64), "dones": array((n_envs,), np.bool_),
               "messages": [ctx.RawArray(ctypes.c_uint8, MESSAGE_BYTES)
                            for _ in range(n_workers)]}
        return cls(raw, n_envs, observation_space.shape, observation_space.dtype,
                   action_space.shape, action_space.dtype)

    def put(self, worker: int, value) -> None:
        data = pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL)
        if len(data) > MESSAGE_BYTES:
            raise RuntimeError(f"SharedMemoryVecEnv: a message of {len(data)} bytes does not fit "
                               f"the {MESSAGE_BYTES}-byte buffer of worker {worker}")
        self.messages[worker][:len(data)] = np.frombuffer(data, dtype=np.uint8)
        self.lengths[worker] = len(data)

    def get(self, worker: int):
        return pickle.loads(self.messages[worker][:self.lengths[worker]].tobytes())


def _wait_for_command(shared: _Shared, worker: int, wake, spin_s: float, learner: int) -> int:
    """Spin on the worker's flag; after `spin_s` without a command, sleep until woken."""
    flags = shared.flags
    while True:
        start = time.perf_counter()
        while time.perf_counter() - start < spin_s:
            for _ in range(SPINS_PER_YIELD):
                command = flags[worker]
                if command > IDLE:  # FAILED (< IDLE) is this worker's report, not a command
                    return int(command)
            os.sched_yield()
        # Clear, check, then wait: a command raised after the check also sets the event.
        wake.clear()
        command = flags[worker]
        if command > IDLE:
            return int(command)
        wake.wait(timeout=1.0)
        try:
            os.kill(learner, 0)
        except ProcessLookupError:  # the learner died: do not linger
            raise SystemExit(0) from None


def _report(shared: _Shared, worker: int, error: BaseException) -> None:
    """The error (if it pickles) and its traceback for the learner, which re-raises it."""
    text = traceback.format_exc()
    try:
        shared.put(worker, (error, text))
    except Exception:
        shared.put(worker, (None, text))
    shared.flags[worker] = FAILED


def _worker(worker: int, first: int, make_block: CloudpickleWrapper, raw: dict, spec, wake,
            spin_s: float, learner: int) -> None:
    # Ctrl-C and TERM (to the process group) are the learner's to handle: it closes the workers
    # once it has saved what it needs; a learner that dies without that is noticed (os.kill).
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    shared = _Shared(raw, *spec)
    try:
        vec = make_block.var()
    except BaseException as error:
        _report(shared, worker, error)
        return
    rows = slice(first, first + vec.num_envs)
    shared.flags[worker] = IDLE
    while True:
        command = _wait_for_command(shared, worker, wake, spin_s, learner)
        try:
            if command == STEP:
                vec.step_async(shared.actions[rows])
                obs, rewards, dones, infos = vec.step_wait()
                shared.obs[rows], shared.rewards[rows], shared.dones[rows] = obs, rewards, dones
                shared.put(worker, (infos, vec.reset_infos))
            elif command == CALL:
                name, args, kwargs = shared.get(worker)
                shared.put(worker, _call(vec, name, args, kwargs, shared, rows))
            elif command == CLOSE:
                vec.close()
                shared.flags[worker] = IDLE
                return
        except BaseException as error:
            _report(shared, worker, error)
            continue
        shared.flags[worker] = IDLE


def _call(vec: VecEnv, name: str, args, kwargs, shared: _Shared | None, rows):
    """One VecEnv call on a block (`reset` writes its observations into shared memory)."""
    if name == "reset":
        vec._seeds, vec._options = list(args[0]), list(args[1])
        obs = vec.reset()
        if shared is None:
            return obs, vec.reset_infos
        shared.obs[rows] = obs
        return vec.reset_infos
    return getattr(vec, name)(*args, **kwargs)


def _start_forkserver_ignoring_term() -> None:
    """Start multiprocessing's forkserver (if it is not running) with TERM ignored.  It runs in
    the learner's process group, so the TERM that stops a run (sent to the group) would kill it,
    and the workers' exit codes come through it: the learner then reads every live worker as
    dead (exit code 255) and fails instead of saving.  An ignored signal stays ignored across the
    forkserver's exec, and its own handlers leave TERM alone."""
    from multiprocessing import forkserver

    if threading.current_thread() is not threading.main_thread():
        return  # signal.signal works only there; the first Process.start starts the server
    before = signal.signal(signal.SIGTERM, signal.SIG_IGN)
    try:
        forkserver.ensure_running()
    finally:
        signal.signal(signal.SIGTERM, before)


class SharedMemoryVecEnv(VecEnv):
    """`SharedMemoryVecEnv(env_fns, processes=2)`: the envs of `env_fns` in `processes` processes
    (this one included), stepped in lockstep through shared memory; see the module docstring.
    `SharedMemoryVecEnv(block_fns, block_sizes=[16, 16])`: one process per factory, each
    building a VecEnv of that many envs.  Observation and action spaces must be array spaces
    (Box, Discrete; not Dict or Tuple)."""

    def __init__(self, env_fns: list[Callable], processes: int | None = None,
                 start_method: str | None = None, spin_s: float = 0.05,
                 block_sizes: list[int] | None = None):
        if block_sizes is not None:
            if len(block_sizes) != len(env_fns) or min(block_sizes, default=0) < 1:
                raise ValueError(f"SharedMemoryVecEnv: {len(env_fns)} block factories need as "
                                 f"many block sizes >= 1, got {block_sizes}")
            bounds = np.concatenate([[0], np.cumsum(block_sizes)])
            makers = list(env_fns)
        else:
            processes = min(processes or os.cpu_count() or 1, len(env_fns))
            if processes < 1:
                raise ValueError(f"SharedMemoryVecEnv: processes must be >= 1, got {processes}")
            bounds = np.linspace(0, len(env_fns), processes + 1).round().astype(int)
            makers = [functools.partial(DummyVecEnv, env_fns[a:b])
                      for a, b in zip(bounds[:-1], bounds[1:])]
        n_envs, processes = int(bounds[-1]), len(makers)
        self._blocks = [(int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:])]
        self._spin_s = spin_s
        ctx = mp.get_context(start_method or ("forkserver" if "forkserver" in
                                               mp.get_all_start_methods() else "spawn"))
        # The local block first: it gives the spaces the shared buffers are shaped by.
        self._local = makers[0]()
        if self._local.num_envs != self._blocks[0][1]:
            raise ValueError(f"SharedMemoryVecEnv: block 0 built {self._local.num_envs} envs, "
                             f"expected {self._blocks[0][1]}")
        obs_space, act_space = self._local.observation_space, self._local.action_space
        for what, space in (("observation", obs_space), ("action", act_space)):
            if not isinstance(getattr(space, "shape", None), tuple) or space.dtype is None:
                raise TypeError(f"SharedMemoryVecEnv: the {what} space must be an array space "
                                f"(Box, Discrete), got {space}")
        n_workers = processes - 1
        if n_workers and ctx.get_start_method() == "forkserver":
            _start_forkserver_ignoring_term()
        self._shared = _Shared.allocate(ctx, max(n_workers, 1), n_envs, obs_space, act_space)
        self._wakes = [ctx.Event() for _ in range(n_workers)]
        self._workers = []
        self._shared.flags[:] = STARTING
        for w, (a, b) in enumerate(self._blocks[1:]):
            process = ctx.Process(
                target=_worker, daemon=True,
                args=(w, a, CloudpickleWrapper(makers[w + 1]), self._shared.raw,
                      self._shared.spec, self._wakes[w], spin_s, os.getpid()))
            process.start()
            self._workers.append(process)
        try:
            self._wait(range(n_workers))
        except BaseException:
            for process in self._workers:
                process.terminate()
            self._local.close()
            raise
        self.processes = processes
        self.closed = False
        super().__init__(n_envs, obs_space, act_space)

    # -- the lockstep -------------------------------------------------------------------------

    def _error(self, w: int) -> BaseException:
        """Worker w's error, re-raisable here, with where it happened as a note."""
        self._shared.flags[w] = IDLE
        error, text = self._shared.get(w)
        where = f"in SharedMemoryVecEnv worker {w + 1} (envs {self._blocks[w + 1]}):\n{text}"
        if error is None:
            return RuntimeError(where)
        error.add_note(where)
        return error

    def _wait(self, workers) -> None:
        """Spin until the workers are done (then sleep-poll, for long calls), checking they live;
        raise the first worker's error once all are done."""
        flags = self._shared.flags
        failed = []
        for w in workers:
            start, spins = time.perf_counter(), 0
            while flags[w] > IDLE:
                spins += 1
                if spins % SPINS_PER_YIELD == 0:
                    os.sched_yield()
                if time.perf_counter() - start > self._spin_s:
                    time.sleep(0.0005)
                    if not self._workers[w].is_alive():
                        raise RuntimeError(f"SharedMemoryVecEnv worker {w + 1} (envs "
                                           f"{self._blocks[w + 1]}) died "
                                           f"(exit code {self._workers[w].exitcode})")
            if flags[w] == FAILED:
                failed.append(self._error(w))
        if failed:
            raise failed[0]

    def _command(self, w: int, command: int) -> None:
        self._shared.flags[w] = command
        self._wakes[w].set()

    def step_async(self, actions: np.ndarray) -> None:
        shared = self._shared
        a, b = self._blocks[0]
        shared.actions[b:] = actions[b:]
        for w in range(len(self._workers)):
            self._command(w, STEP)
        self._local.step_async(actions[a:b])

    def step_wait(self):
        obs, rewards, dones, infos = self._local.step_wait()
        reset_infos = list(self._local.reset_infos)
        infos = list(infos)
        self._wait(range(len(self._workers)))
        shared, n = self._shared, self._blocks[0][1]
        for w in range(len(self._workers)):
            block_infos, block_reset_infos = shared.get(w)
            infos += block_infos
            reset_infos += block_reset_infos
        self.reset_infos = reset_infos
        return (np.concatenate([obs, shared.obs[n:]]),
                np.concatenate([rewards, shared.rewards[n:]]).astype(rewards.dtype),
                np.concatenate([dones, shared.dones[n:]]), infos)

    def reset(self):
        shared = self._shared
        for w, (a, b) in enumerate(self._blocks[1:]):
            shared.put(w, ("reset", (self._seeds[a:b], self._options[a:b]), {}))
            self._command(w, CALL)
        a, b = self._blocks[0]
        obs, local_infos = _call(self._local, "reset", (self._seeds[a:b], self._options[a:b]),
                                 {}, None, None)
        self.reset_infos = list(local_infos)
        self._wait(range(len(self._workers)))
        for w in range(len(self._workers)):
            self.reset_infos += shared.get(w)
        self._reset_seeds()
        self._reset_options()
        return np.concatenate([obs, shared.obs[b:]])

    # -- everything else: one call per block, with the block's own indices ----------------------

    def _per_block(self, name: str, indices, *args, **kwargs) -> list[Any]:
        wanted = list(self._get_indices(indices))
        calls = []
        for block, (a, b) in enumerate(self._blocks):
            local = [i - a for i in wanted if a <= i < b]
            if local:
                calls.append((block, local))
        for block, local in calls:
            if block:
                self._shared.put(block - 1, (name, args, {**kwargs, "indices": local}))
                self._command(block - 1, CALL)
        if not calls:
            return []
        results = {}
        try:
            if calls[0][0] == 0:
                results[0] = getattr(self._local, name)(*args, **kwargs, indices=calls[0][1])
        finally:  # every worker asked must be heard, even when the local call fails
            remote = [block - 1 for block, _ in calls if block]
            self._wait(remote)
        for w in remote:
            results[w + 1] = self._shared.get(w)
        by_index = {}
        for block, local in calls:
            a = self._blocks[block][0]
            values = results[block]
            for i, value in zip(local, [None] * len(local) if values is None else values):
                by_index[a + i] = value
        return [by_index[i] for i in wanted]

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        return self._per_block("get_attr", indices, attr_name)

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        self._per_block("set_attr", indices, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs):
        return self._per_block("env_method", indices, method_name, *method_args,
                               **method_kwargs)

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        return self._per_block("env_is_wrapped", indices, wrapper_class)

    def close(self) -> None:
        if self.closed:
            return
        flags = self._shared.flags
        for w, process in enumerate(self._workers):
            # A command in flight (the learner interrupted mid-step) finishes first: its end
            # would overwrite CLOSE.
            deadline = time.perf_counter() + 10.0
            while flags[w] in (STEP, CALL) and process.is_alive() and \
                    time.perf_counter() < deadline:
                time.sleep(0.001)
            if process.is_alive():
                self._command(w, CLOSE)
        for process in self._workers:
            process.join(timeout=10)
            if process.is_alive():
                process.kill()  # it ignores TERM
        self._local.close()
        self.closed = True
