"""The gymnasium environments: a policy at 100 Hz driving the CPG of the locomotion Diagram.

Written directly on a `Simulator` (not pydrake.gym.DrakeGymEnv, which drops `info`, loses
initialization events on reset and reports the time limit as `terminated`).

One `step(a)`:
  1. a (clipped to [-1, 1]; non-finite entries -> 0 and info["action_nonfinite"], or ValueError
     with action.nonfinite = "raise") is scaled to mu, omega, x_off (dt_drake.task.actions) and
     written into the Diagram's fixed input ports (after `randomisation.action_latency_steps`);
  2. one `Simulator.AdvanceTo(t + 0.01)`: the control period's physics / PD steps
     (scenario.plant_config.time_step, 1 ms by default; any step dividing 10 ms, e.g. 5 ms to
     train fast) and its ten 1 ms oscillator sub-steps, computed once (held-drive mode);
  3. the Diagram's output ports are read once; observation, reward terms, termination and info
     are computed from those values in numpy.

Episode ends: `terminated` on a fall (base below episode.fall_height, or trunk normal contact force
above episode.trunk_contact_threshold); `truncated` at the time limit (episode.duration), on a
physics failure (a RuntimeError from the Simulator: info["termination_reason"] = "physics_error",
info["physics_error"] = the message; the observation is the last valid one and the reward 0), or on
a non-finite robot state ("nonfinite_state").  The final step's info carries
info["episode_metrics"] (dt_drake.analysis.metrics.episode_metrics of the episode's 100 Hz buffers).
The metrics use the control rate on purpose: it is the rate at which the policy and the reward
see the robot (the paper penalises the peak force once per control cycle), and it exists at every
physics step (at the 2.5 ms training step there is no 1 kHz signal).  Its cost: stride times are
resolved to 10 ms (2-3 % of a 0.4 s stride; the CV of stride duration carries that quantisation)
and a contact-force peak between two samples is missed, so `peak_force_n` is a lower bound of
the 1 kHz peak.
Calling step() after the end raises RuntimeError: call reset().

Reset: `reset(seed=s)` reseeds the env's RNG; every random draw of an episode (terrain seed, v_des,
initial CPG amplitudes, randomisation) comes from child generators of one draw of that RNG, each
draw in its own stream, so the same seed gives the same terrain, initial state and -- for the same
actions -- the same trajectory.  `options` may give "v_des" (m/s) and "terrain_seed" (int);
`episode.v_des` fixes v_des for every episode (the omega bound stays v_des_range's f(v_des)).
Training aids (dt_drake.envs.aids; `dt-drake train` gives them, evaluation runs none unless
asked): `use_aids([...])` hands the env its aids, whose hooks run at fixed points of every reset
and step; `update_aid(key, **changes)` passes the learner's schedule on (a curriculum level, a
coupling-assist strength).  Reset info "restart_time" is a run-up restart's snapshot time, None
for a standard episode; a restarted episode's metrics count only the gaps still ahead of its
start: gaps_total is the gaps it meets.

Terrain reseeding: the plant's terrain boxes are fixed once the Diagram is built, so a new gap
terrain means a new Diagram (~20 ms build).  Built Diagrams are kept in an LRU cache keyed by the
terrain seed (episode.terrain_cache_size); episode.terrain_pool = 0 draws a fresh seed every reset
(the paper's per-episode width randomisation, one rebuild per episode), N > 0 cycles through N
terrains (no rebuild once cached).  Flat terrain is built once.
"""

from __future__ import annotations

import bisect
import collections
import copy
import itertools
import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import yaml
from gymnasium import spaces

from dt_drake.core import a1, cpg, gaits, robot_state
from dt_drake.core.config import ConfigError
from dt_drake.envs.aids import EpisodeStart, StepView, update_aid
from dt_drake.envs.restarts import Snapshot
from dt_drake.task import observations as obs_mod
from dt_drake.task.policy_io import PolicyIO
from dt_drake.task.config import (CONTROL_DT, EnvConfig, FlatTerrainEnvConfig, FlatWalkEnvConfig)
from dt_drake.task.rewards import RewardSignals, compute_reward
from dt_drake.core.scenario import load_scenario, load_typed

# Ports every step reads besides the observation's.
_BASE_PORTS = ("robot_state", "cpg_state", "applied_torques", "contact_forces",
               "trunk_contact_force")
# Appended only: SeedSequence children are per index, so a new stream leaves the others' draws.
_RNG_STREAMS = ("terrain", "v_des", "cpg", "dynamics", "latency", "noise", "push", "start",
                "restart")


# ------------------------------------------------------------------------------------------ config

def _yaml_text(value) -> str:
    """A value as one line of YAML flow text (floats keep a '.': PyYAML reads 1e-05 as a string)."""
    text = yaml.safe_dump(value, default_flow_style=True, width=10**9)
    return text.removesuffix("\n").removesuffix("\n...").strip()


def settings_to_overrides(settings: dict) -> list[str]:
    """gym.make keyword settings -> `key.path=value` overrides ("__" separates keys too)."""
    return [f"{key.replace('__', '.')}={_yaml_text(value)}" for key, value in settings.items()]


def load_env_config(schema=EnvConfig, config=None, overrides=(), settings=None):
    """The env config: `config` is None (the schema's defaults), a YAML path, a mapping or an
    EnvConfig instance; then `overrides` ("key.path=value") and keyword `settings` on top."""
    overrides = list(overrides) + settings_to_overrides(settings or {})
    if config is None or isinstance(config, (str, Path)):
        return load_scenario(config, overrides, schema=schema)
    if isinstance(config, EnvConfig):
        from pydrake.common.yaml import yaml_dump_typed

        data = yaml.safe_load(yaml_dump_typed(config))
    elif isinstance(config, dict):
        data = config
    else:
        raise ConfigError(f"config: expected a path, a mapping or an EnvConfig, got {config!r}")
    return load_typed(data, overrides, schema, source="env config")


# ------------------------------------------------------------------------------------- simulation

class _Sim:
    """One built Diagram with its Simulator, context and port handles; `build` numbers it among
    every Diagram this process built."""

    _builds = itertools.count()

    def __init__(self, scenario, ports):
        from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

        from dt_drake.diagrams.locomotion import build_locomotion_diagram

        self.build = next(self._builds)
        self.locomotion = d = build_locomotion_diagram(scenario, drive="external")
        self.diagram = d.diagram
        self.simulator = Simulator(d.diagram)
        ApplySimulatorConfig(scenario.simulator_config, self.simulator)
        self.context = self.simulator.get_mutable_context()
        # A pristine context to reset from: Diagram.SetDefaultContext leaves the plant's sampled
        # output memory (contact results of the last step) in place, copying this does not.
        self.default_context = self.diagram.CreateDefaultContext()
        self.plant_context = d.plant.GetMyMutableContextFromRoot(self.context)
        self.inputs = {name: self.diagram.GetInputPort(name).FixValue(self.context, np.zeros(4))
                       for name in ("mu", "omega", "x_offset")}
        self.ports = {name: self.diagram.GetOutputPort(name) for name in ports}
        self.trunk = d.plant.GetBodyByName(a1.BASE_LINK)
        self.default_inertia = self.trunk.default_spatial_inertia()
        self.coupling = ("none", 0.0)  # the coupling assist its oscillators have (set_coupling)
        self.gaps = d.terrain.gaps
        self.gap_ends = [float(x) for x in d.terrain.gap_ends]
        self.feature_sizes = {k: self.diagram.GetOutputPort(k).size()
                              for k in ("lidar", "height_scan")}
        self.default_gains = [(d.plant.get_joint_actuator(i).get_controller_gains().p,
                               d.plant.get_joint_actuator(i).get_controller_gains().d)
                              for i in d.plant.GetJointActuatorIndices()]

    def read(self) -> dict:
        ctx = self.context
        return {name: port.Eval(ctx) for name, port in self.ports.items()}

    def set_drive(self, mu, omega, x_offset) -> None:
        for name, value in (("mu", mu), ("omega", omega), ("x_offset", x_offset)):
            self.inputs[name].GetMutableData().get_mutable_value().SetFromVector(value)

    # -- randomisation helpers (context-level, undone by the reset's context copy) --

    def set_friction(self, mu: float) -> None:
        from pydrake.geometry import ProximityProperties, Role, RoleAssign
        from pydrake.multibody.plant import CoulombFriction

        sg = self.locomotion.scene_graph
        sg_context = sg.GetMyMutableContextFromRoot(self.context)
        inspector = sg.get_query_output_port().Eval(sg_context).inspector()
        source = self.locomotion.plant.get_source_id()
        for gid in inspector.GetAllGeometryIds(Role.kProximity):
            props = ProximityProperties(inspector.GetProximityProperties(gid))
            props.UpdateProperty("material", "coulomb_friction", CoulombFriction(mu, mu))
            sg.AssignRole(sg_context, source, gid, props, RoleAssign.kReplace)

    def set_trunk_inertia(self, added_mass: float, com_offset) -> None:
        """The trunk's mass and CoM in the plant and in the DCM estimator's model of it."""
        try:
            M = a1.trunk_spatial_inertia(self.default_inertia, added_mass, com_offset)
        except ValueError as e:
            raise ConfigError(f"randomisation.added_base_mass: {e}") from None
        self.trunk.SetSpatialInertiaInBodyFrame(self.plant_context, M)
        if self.diagram.HasSubsystemNamed("dcm_estimator"):
            dcm = self.diagram.GetSubsystemByName("dcm_estimator")
            dcm.set_trunk_offset(dcm.GetMyMutableContextFromRoot(self.context), added_mass,
                                 com_offset)

    def set_gain_scale(self, scale: float) -> None:
        """Scale Kp, Kd of every joint (model-level gains, re-set at every reset)."""
        from pydrake.multibody.tree import PdControllerGains

        plant = self.locomotion.plant
        for i, (p, d) in zip(plant.GetJointActuatorIndices(), self.default_gains):
            plant.get_mutable_joint_actuator(i).set_controller_gains(
                PdControllerGains(p=p * scale, d=d * scale))

    def set_push(self, force_xy) -> None:
        from pydrake.multibody.math import SpatialForce
        from pydrake.multibody.plant import ExternallyAppliedSpatialForce

        forces = []
        if force_xy is not None:
            f = ExternallyAppliedSpatialForce()
            f.body_index = self.trunk.index()
            f.p_BoBq_B = np.zeros(3)
            f.F_Bq_W = SpatialForce(np.zeros(3), np.array([force_xy[0], force_xy[1], 0.0]))
            forces.append(f)
        self.locomotion.plant.get_applied_spatial_force_input_port().FixValue(
            self.plant_context, forces)


# ------------------------------------------------------------------------------------------- env

class LocomotionEnv(gym.Env):
    """Base class of dt_drake/GapCrossing-v0 and dt_drake/FlatTerrain-v0 (see the module doc).

    gym.make(id, config=None | path | mapping | EnvConfig, overrides=["key.path=value", ...],
             **settings)  -- settings are more overrides, e.g. episode__duration=5.0 or
             **{"reward.power_mode": "paper_formula"}.
    """

    metadata = {"render_modes": [], "render_fps": int(round(1 / CONTROL_DT))}
    config_schema = EnvConfig

    def __init__(self, config=None, overrides=(), render_mode=None, **settings):
        if render_mode is not None:
            raise ValueError(f"render_mode {render_mode!r} is not supported (use dt-drake "
                             "simulate --html for replays)")
        self.render_mode = None
        self.config = cfg = load_env_config(self._schema(settings), config, overrides, settings)
        self.groups = obs_mod.resolve_groups(cfg.observation.groups)
        ports = set(_BASE_PORTS) | set(obs_mod.required_ports(self.groups))
        if cfg.episode.metrics_dcm:
            ports.add("dcm_offset")
        self._port_names = tuple(sorted(ports))
        self._cache: collections.OrderedDict = collections.OrderedDict()
        self._flat = cfg.scenario.terrain.kind == "flat"
        self._sim = self._get_sim(None if self._flat else cfg.scenario.terrain.seed)
        self._feature_sizes = self._sim.feature_sizes
        # The observation and action chain the Diagram's PolicySystem runs too.
        self.io = PolicyIO(cfg, self._feature_sizes)
        self.actions = self.io.actions
        n_act = cfg.action.size
        n_obs = self.io.observation_size
        self.action_space = spaces.Box(-self.actions.bound, self.actions.bound, (n_act,),
                                       np.float32)
        self.observation_space = spaces.Box(-np.inf, np.inf, (n_obs,), np.float32)
        self._slices = self.io.slices
        try:
            self._noise_std = obs_mod.noise_std(cfg.randomisation.observation_noise,
                                                self._slices, n_obs)
        except ValueError as e:
            raise ConfigError(f"randomisation.observation_noise.{e}") from None
        self._has_noise = bool(self._noise_std.any())
        self._n_steps = int(round(cfg.episode.duration / CONTROL_DT))
        self._phases = gaits.gait_phases("trot" if cfg.scenario.cpg.gait == "none"
                                         else cfg.scenario.cpg.gait)
        self._done = True
        self.v_des = float(cfg.episode.v_des_range[0])
        self.aids = []  # training aids (use_aids), in the order their hooks run

    def _schema(self, settings):
        return self.config_schema

    @property
    def v_des(self) -> float:
        """The episode's commanded speed (m/s), the observation's v_des."""
        return self.io.v_des

    @v_des.setter
    def v_des(self, value: float) -> None:
        self.io.v_des = float(value)

    # --------------------------------------------------------------------------- public handles

    @property
    def locomotion(self):
        """The current episode's LocomotionDiagram (dt_drake.diagrams.locomotion)."""
        return self._sim.locomotion

    @property
    def simulator(self):
        return self._sim.simulator

    @property
    def context(self):
        return self._sim.context

    @property
    def terrain(self):
        return self._sim.locomotion.terrain

    @property
    def observation_slices(self) -> dict[str, slice]:
        return dict(self._slices)

    def use_aids(self, aids) -> None:
        """Run these training aids (dt_drake.envs.aids) from the next reset on, in this order, in
        place of any before; each is checked against this env (ConfigError naming its key) and
        keeps its own state (a copy: one aid object may serve many envs)."""
        taken = []
        for aid in aids:
            aid = copy.deepcopy(aid)
            aid.attach(self)
            taken.append(aid)
        self.aids = taken

    def update_aid(self, key: str, **changes) -> None:
        """The learner's schedule for the aid of training-config key `key` (e.g. "curriculum",
        level=2); it takes effect at the next reset."""
        update_aid(self.aids, self, key, **changes)

    def set_robot_state(self, x: np.ndarray) -> None:
        """Overwrite the robot state (dt_drake.core.robot_state layout) mid-episode (tests, debugging).
        """
        self._sim.locomotion.set_robot_state(self._sim.context, np.asarray(x, dtype=float))

    # ------------------------------------------------------------------------------ internals

    def _get_sim(self, terrain_seed) -> _Sim:
        key = self._sim_key = terrain_seed
        sim = self._cache.get(key)
        if sim is not None:
            self._cache.move_to_end(key)
            return sim
        scenario = self.config.scenario
        if terrain_seed is not None:
            scenario = copy.deepcopy(scenario)
            scenario.terrain.seed = int(terrain_seed)
        sim = _Sim(scenario, self._port_names)
        self._cache[key] = sim
        while len(self._cache) > self.config.episode.terrain_cache_size:
            self._cache.popitem(last=False)
        return sim

    def _set_gap_level(self, level: int, widths) -> None:
        """The curriculum's: the next episodes draw gap widths from U[widths] m.  Built terrains
        of the old widths are dropped (and with them the aids' snapshots)."""
        terrain = copy.deepcopy(self.config.scenario.terrain)
        terrain.gap_width_min, terrain.gap_width_max = float(widths[0]), float(widths[1])
        terrain.validate("gap width range")
        self.config.scenario.terrain = terrain
        self._cache.clear()
        for aid in self.aids:
            aid.terrain_changed(self)

    def _built(self, snap: Snapshot) -> bool:
        """Whether the Diagram `snap` was taken in is still in the cache (not a rebuild of it)."""
        sim = self._cache.get(snap.terrain_key)
        return sim is not None and sim.build == snap.build

    def _terrain_seed(self, rng, options):
        if self._flat:
            return None
        if "terrain_seed" in options:
            return int(options["terrain_seed"])
        pool = self.config.episode.terrain_pool
        if pool == 0:
            return int(rng.integers(0, 2**31 - 1))
        return self.config.scenario.terrain.seed + int(rng.integers(0, pool))

    def _restore(self, snap: Snapshot) -> None:
        """Continue a saved episode: its context (time and state), drive and episode state."""
        sim = self._sim
        sim.context.SetTimeStateAndParametersFrom(snap.context)
        self._step = snap.step
        self.v_des = snap.v_des
        self.actions.set_omega_max(snap.omega_max)
        self._prev_action = snap.prev_action.copy()
        self._queue = collections.deque(a.copy() for a in snap.queue)
        self._latency = len(self._queue)
        sim.set_drive(*self.actions.drive(snap.applied))
        if self.config.randomisation.push_force:
            self._next_push += snap.time

    def _snapshot(self, applied) -> Snapshot:
        """This moment of the episode, enough to continue it exactly (a run-up restart's)."""
        return Snapshot(
            terrain_key=self._sim_key, build=self._sim.build, context=self._sim.context.Clone(),
            step=self._step, applied=applied.copy(),
            prev_action=self._prev_action.copy(), queue=[a.copy() for a in self._queue],
            v_des=self.v_des, omega_max=self.actions.omega_max)

    def _observe(self, signals) -> np.ndarray:
        obs = self.io.observe(signals, self._prev_action)
        if self._has_noise:
            obs = obs + self._rng["noise"].normal(0.0, 1.0, obs.shape) * self._noise_std
            obs = obs.astype(np.float32)
        return obs

    def _record(self, t, signals) -> None:
        if not self.config.episode.metrics:
            return
        b = self._buffers
        b["t"].append(t)
        b["robot_state"].append(signals["robot_state"])
        b["applied_torques"].append(signals["applied_torques"])
        b["contact_forces"].append(signals["contact_forces"])
        if "dcm_offset" in signals:
            b["dcm_offset"].append(signals["dcm_offset"])

    def episode_metrics(self, fell: bool, reason: str | None = None) -> dict | None:
        """Metrics of the episode so far (dt_drake.analysis.metrics.episode_metrics); a fall
        (`reason` "fall" or "trunk_contact", at the last sample) ends their measurement."""
        if not self.config.episode.metrics:
            return None
        from dt_drake.analysis.report import metrics_from_logs

        logs = {k: np.asarray(v, dtype=float) for k, v in self._buffers.items() if len(v)}
        mass = self._sim.locomotion.plant.CalcTotalMass(self._sim.plant_context)
        # The gaps this episode meets: those whose far edge lies ahead of its start.  All of them
        # from a standstill; a run-up restart among the gaps is not credited with those behind it.
        ahead = [g for g in self._sim.gaps if g[1] >= self._x_start]
        fall_time = float(logs["t"][-1]) if fell and "t" in logs else None
        return metrics_from_logs(logs, mass, ahead, fell=fell,
                                 fall_height=self.config.episode.fall_height,
                                 fall_time=fall_time,
                                 fall_cause="base_height" if reason == "fall" else reason)

    def _randomise(self, sim: _Sim) -> dict:
        r = self.config.randomisation
        rng = self._rng["dynamics"]
        drawn = {}
        if r.friction:
            drawn["friction"] = float(rng.uniform(*r.friction))
            sim.set_friction(drawn["friction"])
        if r.added_base_mass or r.base_com_offset:
            dm = float(rng.uniform(*r.added_base_mass)) if r.added_base_mass else 0.0
            dc = rng.uniform(-1.0, 1.0, 3) * np.asarray(r.base_com_offset) \
                if r.base_com_offset else np.zeros(3)
            sim.set_trunk_inertia(dm, dc)
            drawn["added_base_mass"], drawn["base_com_offset"] = dm, dc
        return drawn

    # ----------------------------------------------------------------------------- gym API

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        options = options or {}
        cfg = self.config
        seq = np.random.SeedSequence(int(self.np_random.integers(0, 2**63 - 1)))
        self._rng = {name: np.random.default_rng(s)
                     for name, s in zip(_RNG_STREAMS, seq.spawn(len(_RNG_STREAMS)))}
        terrain_seed = self._terrain_seed(self._rng["terrain"], options)
        start = EpisodeStart(rng=self._rng, options=options, phases=self._phases)
        for aid in self.aids:
            aid.begin(self, start)
        snap = start.snapshot
        sim = self._sim = self._get_sim(snap.terrain_key if snap else terrain_seed)

        lo, hi = cfg.episode.v_des_range
        v_des = float(self._rng["v_des"].uniform(lo, hi))  # drawn always: same streams
        self.io.command(float(options.get("v_des", cfg.episode.v_des or v_des)))  # and f(v_des)
        r = cfg.randomisation
        gain_scale = 1.0
        if r.pd_gain_scale:
            gain_scale = float(self._rng["dynamics"].uniform(*r.pd_gain_scale))
            sim.set_gain_scale(gain_scale)  # model-level: before the context reset below

        ctx = sim.context
        ctx.SetTimeStateAndParametersFrom(sim.default_context)  # t = 0, default state and params
        for aid in self.aids:  # a restart below keeps its snapshot's phases and place
            aid.initial_state(self, start)
        cpg0 = cpg.initial_state(start.phases, cfg.scenario.cpg.initial_amplitude_max,
                                 self._rng["cpg"])
        sim.locomotion.set_cpg_state(ctx, cpg0)
        x0 = sim.locomotion.initial_robot_state(cpg0)
        x0[robot_state.POS.start] += start.x_shift
        sim.locomotion.set_robot_state(ctx, x0)
        drawn = self._randomise(sim)
        drawn.update(start.drawn)
        if r.pd_gain_scale:
            drawn["pd_gain_scale"] = gain_scale

        n_act = cfg.action.size
        self._prev_action = np.zeros(n_act)
        latency = int(self._rng["latency"].integers(r.action_latency_steps[0],
                                                    r.action_latency_steps[1] + 1)) \
            if r.action_latency_steps else 0
        self._latency = latency
        self._queue = collections.deque([np.zeros(n_act)] * latency)
        self._push_steps_left = 0
        self._push = None
        if r.push_force:
            sim.set_push(None)
            self._next_push = float(self._rng["push"].uniform(*r.push_interval))
        drive = self.actions.drive(np.zeros(n_act))
        sim.set_drive(*drive)
        self._step = 0
        if snap is not None:
            self._restore(snap)
        sim.simulator.Initialize()

        signals = sim.read()
        self._done = False
        self._x_prev = signals["robot_state"].copy()
        self._x_start = self._max_x = float(self._x_prev[robot_state.POS][0])
        for aid in self.aids:
            aid.started(self, start)
        self._buffers = collections.defaultdict(list)
        self._record(self._step * CONTROL_DT, signals)
        obs = self._observe(signals)
        self._last_obs = obs
        info = {"v_des": self.v_des, "restart_time": snap.time if snap else None,
                "terrain_seed": sim.locomotion.terrain.seed if not self._flat else None,
                "gaps": [list(g) for g in sim.gaps],
                "omega_max": self.actions.omega_max, "action_latency_steps": self._latency,
                "randomisation": {k: (v.tolist() if isinstance(v, np.ndarray) else v)
                                  for k, v in drawn.items()}}
        return obs, info

    def _end_info(self, info: dict, reason: str, fell: bool) -> None:
        self._done = True
        info["termination_reason"] = reason
        info["episode_metrics"] = self.episode_metrics(fell, reason)

    def step(self, action):
        if self._done:
            raise RuntimeError("the episode has ended (or reset() was never called): call reset()")
        cfg = self.config
        sim = self._sim
        a, nonfinite = self.io.sanitize(action)
        if self._latency:
            self._queue.append(a)
            applied = self._queue.popleft()
        else:
            applied = a
        mu, omega, x_off = self.io.drive(applied)
        sim.set_drive(mu, omega, x_off)
        self._update_push(sim)

        t_next = (self._step + 1) * CONTROL_DT
        info = {"t": t_next, "action_nonfinite": nonfinite}
        try:
            sim.simulator.AdvanceTo(t_next)
        except RuntimeError as e:
            info["physics_error"] = f"simulation failed at t = {sim.context.get_time():.3f} s: {e}"
            self._end_info(info, "physics_error", fell=False)
            return self._last_obs, 0.0, False, True, info
        self._step += 1
        signals = sim.read()
        x = signals["robot_state"]
        if not np.all(np.isfinite(x)):
            info["physics_error"] = f"non-finite robot state at t = {t_next:.3f} s"
            self._end_info(info, "nonfinite_state", fell=False)
            return self._last_obs, 0.0, False, True, info

        base = x[robot_state.POS]
        dx = float(base[0] - self._x_prev[robot_state.POS][0])
        R = robot_state.quat_to_rotation(x[robot_state.QUAT])
        rpy = robot_state.rpy_from_rotation(R)
        v_cap = cfg.reward.v_max if cfg.reward.v_max > 0 else self.v_des
        rs = RewardSignals(dx=dx, dt=CONTROL_DT, v_des=self.v_des, d_max=v_cap * CONTROL_DT,
                           joint_torque=signals["applied_torques"],
                           joint_vel=x[robot_state.JOINT_V],
                           prev_joint_vel=self._x_prev[robot_state.JOINT_V],
                           contact_forces=signals["contact_forces"], roll_pitch=rpy[:2],
                           base_velocity=R.T @ x[robot_state.LIN_VEL],
                           action=a, prev_action=self._prev_action)
        reward, terms = compute_reward(cfg.reward.weights, rs, cfg.reward)
        self._x_prev = x
        self._prev_action = a
        self._max_x = max(self._max_x, float(base[0]))
        self._record(t_next, signals)

        height = float(base[2])
        trunk_force = float(signals["trunk_contact_force"][0])
        fell_height = height < cfg.episode.fall_height
        fell_trunk = 0 <= cfg.episode.trunk_contact_threshold < trunk_force
        terminated = bool(fell_height or fell_trunk)
        truncated = (not terminated) and self._step >= self._n_steps

        obs = self._observe(signals)
        self._last_obs = obs
        base_x = float(base[0])
        step = StepView(base_x=base_x, applied=applied, terminated=terminated)
        for aid in self.aids:
            aid.stepped(self, step)
        gap_index = self._sim.locomotion.terrain.gap_index(base_x) if not self._flat else -1
        info.update({
            "reward_terms": terms,
            "v_x": dx / CONTROL_DT,
            "v_des": self.v_des,
            "base_height": height,
            "base_x": base_x,
            "trunk_contact_force": trunk_force,
            "gap_index": gap_index,
            "gaps_crossed": bisect.bisect_left(self._sim.gap_ends, self._max_x),
            "mu": mu.copy(), "omega": omega.copy(), "x_offset": x_off.copy(),
        })
        if self._push is not None:
            info["push_force"] = self._push.copy()
        if terminated:
            self._end_info(info, "fall" if fell_height else "trunk_contact", fell=True)
        elif truncated:
            self._end_info(info, "time_limit", fell=False)
        return obs, float(reward), terminated, bool(truncated), info

    @staticmethod
    def _set_coupling(sim: _Sim, coupling: tuple[str, float]) -> None:
        """The coupling assist's: couple `sim`'s oscillators so (a system setting, kept across
        resets until set again)."""
        if sim.coupling != coupling:
            sim.locomotion.oscillators.set_coupling(*coupling)
            sim.coupling = coupling

    def _update_push(self, sim: _Sim) -> None:
        r = self.config.randomisation
        if not r.push_force:
            return
        t = self._step * CONTROL_DT
        if self._push is not None:
            self._push_steps_left -= 1
            if self._push_steps_left <= 0:
                self._push = None
                sim.set_push(None)
        if self._push is None and t + 1e-9 >= self._next_push:
            rng = self._rng["push"]
            magnitude = float(rng.uniform(*r.push_force))
            angle = float(rng.uniform(0.0, 2 * math.pi))
            self._push = magnitude * np.array([math.cos(angle), math.sin(angle)])
            self._push_steps_left = max(1, int(round(r.push_duration / CONTROL_DT)))
            self._next_push = t + float(rng.uniform(*r.push_interval))
            sim.set_push(self._push)

    def close(self):
        self._cache.clear()
        super().close()


class GapCrossingEnv(LocomotionEnv):
    """dt_drake/GapCrossing-v0: defaults = dt_drake.task.config.EnvConfig."""

    config_schema = EnvConfig


class FlatTerrainEnv(LocomotionEnv):
    """dt_drake/FlatTerrain-v0: defaults = FlatTerrainEnvConfig (trot); gym.make(...,
    gait="walk") starts from FlatWalkEnvConfig instead."""

    config_schema = FlatTerrainEnvConfig

    def __init__(self, config=None, overrides=(), render_mode=None, gait="trot", **settings):
        if gait not in ("trot", "walk"):
            raise ConfigError(f"gait: expected 'trot' or 'walk', got {gait!r}")
        self._gait = gait
        super().__init__(config, overrides, render_mode, **settings)

    def _schema(self, settings):
        return FlatWalkEnvConfig if self._gait == "walk" else FlatTerrainEnvConfig
