"""The batched engine's env: N robots of one plant (`dt_drake.builders.fleet`) as an SB3 VecEnv.

Each index of the VecEnv is one robot, with the episode semantics of `LocomotionEnv` (its module
doc): the same config (dt_drake.task.config), action map, observation groups, reward terms,
termination, time limit and episode metrics, computed from the same numpy functions.  One
`step` writes all N drives, advances the one Simulator by 10 ms (every robot's physics steps,
oscillator and pattern-formation updates together) and reads each port once for all robots.
A robot whose episode ends is reset alone, auto-reset as SB3's DummyVecEnv does
(`infos[k]["terminal_observation"]`, `"TimeLimit.truncated"`), while the others run on: its
plant state, oscillator state and lane are set in the context; time runs on for all.

Terrain: a pool of lanes built once (`dt_drake.builders.fleet`); a reset puts the robot on a free
lane of the current width level drawn from its terrain stream.  With a curriculum aid the pool
holds `lanes_per_level` lanes of each of its levels, and `update_aid("curriculum", level=k)`
moves later resets to level k's lanes.  On gap terrain a robot that leaves its lane (|y - lane
centre| above half the lane spacing) ends its episode as truncated, reason "left_lane"; on flat
ground robots wander freely (they cannot touch each other), as the single env's robot does.

Differences from `LocomotionEnv`, refused with a ConfigError naming the setting rather than
run differently: no lidar / height-scan observation groups, no DCM metrics, no PD-gain, latency
or push randomisation.  Training aids (dt_drake.envs.aids): the curriculum, start_x_range and
random_phase_share, with the single env's draws; run-up restarts and the coupling assist are
refused by key (their NOT_BATCHED says why).  Friction: the plant's
contact friction of a robot on ground of mu_g is 2 mu_r mu_g / (mu_r + mu_g); the ground gets the
range's upper end and each robot's geometries the mu_r giving its drawn friction.

A physics failure (a RuntimeError of the Simulator) ends every robot's episode as truncated
("physics_error") and resets them all.
"""

from __future__ import annotations

import bisect
import copy
import math

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env import VecEnv

from dt_drake.core import a1, cpg, gaits, robot_state
from dt_drake.builders.plant import initial_robot_state
from dt_drake.core.config import ConfigError
from dt_drake.envs.aids import EpisodeStart, refused_on_batched, update_aid
from dt_drake.task import observations as obs_mod
from dt_drake.task.actions import ActionMap
from dt_drake.task.config import CONTROL_DT, omega_upper_bound
from dt_drake.task.rewards import RewardSignals, compute_reward
from dt_drake.core.terrain import TerrainMap

# Same streams, same order as LocomotionEnv's: a robot's draws for a seed match the single env's
# (its "terrain" stream picks a lane instead of a terrain seed).
_RNG_STREAMS = ("terrain", "v_des", "cpg", "dynamics", "latency", "noise", "push", "start",
                "restart")
_UNSUPPORTED_RANDOMISATION = ("pd_gain_scale", "action_latency_steps", "push_force")
_UNSUPPORTED_GROUPS = ("lidar", "height_scan")


def env_schema(env_id: str):
    """The config schema of a registered dt_drake env id."""
    import dt_drake.envs  # noqa: F401  (registers the ids)

    try:
        spec = gym.spec(env_id)
    except gym.error.Error as e:
        raise ConfigError(f"env_id: {e}") from None
    module, name = spec.entry_point.split(":")
    import importlib

    return getattr(importlib.import_module(module), name).config_schema


def check_batched(config) -> None:
    """ConfigError for what the batched engine does not run (see the module doc)."""
    r = config.randomisation
    for name in _UNSUPPORTED_RANDOMISATION:
        if getattr(r, name):
            raise ConfigError(f"randomisation.{name}: not on the batched engine (engine: single "
                              "runs it)")
    groups = obs_mod.resolve_groups(config.observation.groups)
    for name in _UNSUPPORTED_GROUPS:
        if name in groups:
            raise ConfigError(f"observation.groups: {name} is not served by the batched engine's "
                              "gap sensor (engine: single runs it)")
    if config.episode.metrics_dcm:
        raise ConfigError("episode.metrics_dcm: the batched engine has no DCM estimator "
                          "(engine: single runs it)")


def lane_pool(terrain_config, lanes_per_level: int, width_levels, seed: int) -> list[TerrainMap]:
    """The lanes: `lanes_per_level` terrains of each width level ([min, max] m; None: the
    config's own), seeds seed, seed + 1, ... across the pool."""
    pool = []
    for level, widths in enumerate(width_levels):
        config = copy.deepcopy(terrain_config)
        if widths is not None:
            config.gap_width_min, config.gap_width_max = float(widths[0]), float(widths[1])
            config.validate("gap width level")
        pool += [TerrainMap.build(config, seed + level * lanes_per_level + j)
                 for j in range(lanes_per_level)]
    return pool


class BatchedVecEnv(VecEnv):
    """`BatchedVecEnv(config, num_robots, lanes_per_level=0, aids=(), seed=0)`:
    `config` is the env's EnvConfig (resolved; `load_env_config`).  lanes_per_level 0: twice the
    robots, or episode.terrain_pool if larger.  aids: the training aids (dt_drake.envs.aids;
    a curriculum's [min, max] gap widths give the pool's levels, else the config's widths
    only).  seed: the first lane's terrain seed is scenario.terrain.seed + seed * (lanes in the
    pool) (a worker's own lanes)."""

    def __init__(self, config, num_robots: int, lanes_per_level: int = 0, aids=(),
                 seed: int = 0):
        from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

        from dt_drake.builders.fleet import build_fleet, lane_spacing

        check_batched(config)
        for key, why in refused_on_batched(aids):
            raise ConfigError(f"{key}: not on the batched engine: {why} (engine: single runs it)")
        self.config = cfg = copy.deepcopy(config)
        self.num_robots = N = int(num_robots)
        terrain = cfg.scenario.terrain
        self._flat = terrain.kind == "flat"
        friction = cfg.randomisation.friction
        if friction:  # the ground at the range's top; each robot's geometries give its draw
            terrain.friction = float(friction[1])
        self.aids = [copy.deepcopy(a) for a in aids]
        for aid in self.aids:
            aid.attach(self)
        width_levels = [a.levels for a in self.aids if a.KEY == "curriculum"]
        self._levels = [None] if self._flat or not width_levels else width_levels[0]
        self._level = 0
        if self._flat:
            lanes = None
            self._lanes_per_level = N
        else:
            per = lanes_per_level or max(2 * N, cfg.episode.terrain_pool)
            if per < N:
                raise ConfigError(f"lanes_per_level: {per} lanes cannot hold {N} robots")
            self._lanes_per_level = per
            first = terrain.seed + seed * per * len(self._levels)
            lanes = lane_pool(terrain, per, self._levels, first)
        self.fleet = fleet = build_fleet(cfg.scenario, N, lanes)
        # Robots never touch each other (their contact is filtered out), so on flat ground a lane
        # is only where a robot starts; on gaps its observations are its lane's terrain.
        self._half_lane = math.inf if self._flat else lane_spacing(cfg.scenario) / 2
        self.simulator = Simulator(fleet.diagram)
        ApplySimulatorConfig(cfg.scenario.simulator_config, self.simulator)
        self.context = self.simulator.get_mutable_context()
        self.plant_context = fleet.plant.GetMyMutableContextFromRoot(self.context)
        self._inputs = {name: fleet.diagram.GetInputPort(name).FixValue(
            self.context, np.zeros(4 * N)) for name in ("mu", "omega", "x_offset")}

        self.groups = obs_mod.resolve_groups(cfg.observation.groups)
        self._actions = ActionMap(cfg.action)
        n_act = cfg.action.size
        n_obs = obs_mod.observation_size(self.groups, n_act)
        self._slices = obs_mod.group_slices(self.groups, n_act)
        try:
            self._noise_std = obs_mod.noise_std(cfg.randomisation.observation_noise,
                                                self._slices, n_obs)
        except ValueError as e:
            raise ConfigError(f"randomisation.observation_noise.{e}") from None
        ports = {"robot_state", "cpg_state", "applied_torques", "contact_forces",
                 "trunk_contact_force"} | set(obs_mod.required_ports(self.groups))
        self._ports = {name: fleet.port(name) for name in sorted(ports)}
        self._phases = gaits.gait_phases("trot" if cfg.scenario.cpg.gait == "none"
                                         else cfg.scenario.cpg.gait)
        self._n_steps = int(round(cfg.episode.duration / CONTROL_DT))
        self._trunks = [fleet.plant.GetBodyByName(a1.BASE_LINK, m) for m in fleet.models]
        self._default_inertia = [b.default_spatial_inertia() for b in self._trunks]
        self._geometries = [fleet.plant.CollectRegisteredGeometries(
            [fleet.plant.get_body(b) for b in fleet.plant.GetBodyIndices(m)]) for m in fleet.models]
        self._mass = [fleet.plant.CalcTotalMass(self.plant_context, [m]) for m in fleet.models]

        self._rngs = [np.random.default_rng() for _ in range(N)]
        self._rng = [None] * N
        self._lane = np.full(N, -1)
        self._low = np.tile(self._actions.low, (N, 1))
        self._half = np.tile(self._actions._half, (N, 1))
        self._v_des = np.full(N, float(cfg.episode.v_des_range[0]))
        self._omega_max = np.full(N, self._actions.omega_max)
        self._prev_action = np.zeros((N, n_act))
        self._x_prev = np.zeros((N, robot_state.SIZE))
        self._steps = np.zeros(N, dtype=int)
        self._x_start = np.zeros(N)
        self._max_x = np.zeros(N)
        self._buffers = [None] * N
        self._drawn = [{} for _ in range(N)]
        self._actions_in = None
        self._tick = 0  # control periods simulated
        self.render_mode = None
        bound = self._actions.bound
        super().__init__(N, spaces.Box(-np.inf, np.inf, (n_obs,), np.float32),
                         spaces.Box(-bound, bound, (n_act,), np.float32))
        self._seeds = [None] * N
        self._options = [{} for _ in range(N)]

    # -------------------------------------------------------------------------------- resets

    def _free_lane(self, k: int, rng) -> int:
        if self._flat:
            return k
        first = self._level * self._lanes_per_level
        taken = set(self._lane.tolist()) - {self._lane[k]}
        free = [j for j in range(first, first + self._lanes_per_level) if j not in taken]
        return int(free[int(rng.integers(0, len(free)))])

    def _reset_robot(self, k: int, seed=None, options=None) -> dict:
        """Start robot k's next episode (its state, CPG, lane, drive and bookkeeping) at the
        current time; returns its reset info."""
        cfg, fleet = self.config, self.fleet
        options = options or {}
        if seed is not None:
            self._rngs[k] = np.random.default_rng(seed)
        seq = np.random.SeedSequence(int(self._rngs[k].integers(0, 2**63 - 1)))
        rng = self._rng[k] = {name: np.random.default_rng(s)
                              for name, s in zip(_RNG_STREAMS, seq.spawn(len(_RNG_STREAMS)))}
        lane = self._free_lane(k, rng["terrain"])  # drawn always: same streams
        if "lane" in options:
            lane = int(options["lane"])
            if not 0 <= lane < len(self.fleet.lanes) or lane in np.delete(self._lane, k):
                raise ConfigError(f"options.lane: {lane} is not a free lane of this pool "
                                  f"(0-{len(self.fleet.lanes) - 1})")
        self._lane[k] = lane
        lo, hi = cfg.episode.v_des_range
        v_des = float(rng["v_des"].uniform(lo, hi))  # drawn always: same streams
        v_des = self._v_des[k] = float(options.get("v_des", cfg.episode.v_des or v_des))
        self._actions.set_omega_max(omega_upper_bound(cfg.action, v_des, cfg.episode.v_des_range))
        self._omega_max[k] = self._actions.omega_max
        self._low[k], self._half[k] = self._actions.low, self._actions._half

        start = EpisodeStart(rng=rng, options=options, phases=self._phases)
        for aid in self.aids:
            aid.initial_state(self, start)
        cpg0 = cpg.initial_state(start.phases, cfg.scenario.cpg.initial_amplitude_max, rng["cpg"])
        fleet.set_cpg_state(self.context, k, cpg0)
        x0 = fleet.lane_state(initial_robot_state(fleet.scenario, cpg0), lane)
        x0[robot_state.POS.start] += start.x_shift
        fleet.set_robot_state(self.context, k, x0)
        fleet.set_lane(self.context, k, lane)
        self._drawn[k] = self._randomise(k, rng["dynamics"])
        self._drawn[k].update(start.drawn)
        self._prev_action[k] = 0.0
        self._steps[k] = 0
        x = self._robot_state()[k]
        self._x_prev[k] = x
        self._x_start[k] = self._max_x[k] = float(x[robot_state.POS][0])
        # The reset's sample first, as LocomotionEnv's (a fresh context: no torque, no contact).
        self._buffers[k] = {"t": [0.0], "robot_state": [self._lane_frame(x, lane)],
                            "applied_torques": [np.zeros(a1.NUM_JOINTS)],
                            "contact_forces": [np.zeros(4)]}
        gaps = self._gaps(k)
        return {"v_des": v_des, "lane": lane, "restart_time": None,
                "terrain_seed": None if self._flat else fleet.lanes[lane].seed,
                "gaps": [list(g) for g in gaps], "omega_max": float(self._omega_max[k]),
                "action_latency_steps": 0,
                "randomisation": {key: (v.tolist() if isinstance(v, np.ndarray) else v)
                                  for key, v in self._drawn[k].items()}}

    def _randomise(self, k: int, rng) -> dict:
        r = self.config.randomisation
        drawn = {}
        if r.friction:
            drawn["friction"] = mu = float(rng.uniform(*r.friction))
            self._set_robot_friction(k, mu)
        if r.added_base_mass or r.base_com_offset:
            dm = float(rng.uniform(*r.added_base_mass)) if r.added_base_mass else 0.0
            dc = rng.uniform(-1.0, 1.0, 3) * np.asarray(r.base_com_offset) \
                if r.base_com_offset else np.zeros(3)
            try:
                M = a1.trunk_spatial_inertia(self._default_inertia[k], dm, dc)
            except ValueError as e:
                raise ConfigError(f"randomisation.added_base_mass: {e}") from None
            self._trunks[k].SetSpatialInertiaInBodyFrame(self.plant_context, M)
            self._mass[k] = self.fleet.plant.CalcTotalMass(self.plant_context,
                                                           [self.fleet.models[k]])
            drawn["added_base_mass"], drawn["base_com_offset"] = dm, dc
        return drawn

    def _set_robot_friction(self, k: int, mu: float) -> None:
        """Robot k's geometries at the mu_r whose contact with the ground gives `mu`."""
        from pydrake.geometry import ProximityProperties, Role, RoleAssign
        from pydrake.multibody.plant import CoulombFriction

        ground = self.config.scenario.terrain.friction
        mu_r = mu * ground / (2.0 * ground - mu)
        sg = self.fleet.scene_graph
        sg_context = sg.GetMyMutableContextFromRoot(self.context)
        inspector = sg.get_query_output_port().Eval(sg_context).inspector()
        source = self.fleet.plant.get_source_id()
        for gid in inspector.GetGeometryIds(self._geometries[k], Role.kProximity):
            props = ProximityProperties(inspector.GetProximityProperties(gid))
            props.UpdateProperty("material", "coulomb_friction", CoulombFriction(mu_r, mu_r))
            sg.AssignRole(sg_context, source, gid, props, RoleAssign.kReplace)

    def reset(self):
        infos = [self._reset_robot(k, self._seeds[k], self._options[k])
                 for k in range(self.num_envs)]
        self.reset_infos = infos
        self._reset_seeds()
        self._reset_options()
        return self._observe_all(reset=np.ones(self.num_envs, dtype=bool))

    # --------------------------------------------------------------------------------- steps

    def _sanitize(self, actions) -> tuple[np.ndarray, np.ndarray]:
        a = np.asarray(actions, dtype=float).reshape(self.num_envs, -1)
        if a.shape[1] != self._actions.size:
            raise ValueError(f"action: expected {self._actions.size} values per robot, got "
                             f"shape {np.shape(actions)}")
        finite = np.isfinite(a)
        nonfinite = ~finite.all(axis=1)
        if nonfinite.any():
            if self.config.action.nonfinite == "raise":
                raise ValueError("action: non-finite entries for robots "
                                 f"{np.flatnonzero(nonfinite).tolist()}")
            a = np.where(finite, a, 0.0)
        bound = self._actions.bound
        return np.clip(a, -bound, bound), nonfinite

    def step_async(self, actions) -> None:
        self._actions_in = actions

    def step_wait(self):
        cfg = self.config
        N = self.num_envs
        a, nonfinite = self._sanitize(self._actions_in)
        u = self._low + (self._actions.normalised(a) + 1.0) * self._half
        self._inputs["mu"].GetMutableData().get_mutable_value().SetFromVector(u[:, 0:4].ravel())
        self._inputs["omega"].GetMutableData().get_mutable_value().SetFromVector(
            u[:, 4:8].ravel())
        x_off = u[:, 8:12] if u.shape[1] == 12 else np.zeros((N, 4))
        self._inputs["x_offset"].GetMutableData().get_mutable_value().SetFromVector(x_off.ravel())
        # Whole control periods from t = 0 (not time + 0.01: its rounding drifts past a physics
        # update, which then falls inside this step instead of the next).
        t_next = (self._tick + 1) * CONTROL_DT
        try:
            self.simulator.AdvanceTo(t_next)
        except RuntimeError as e:
            return self._physics_failure(f"simulation failed at t = "
                                         f"{self.context.get_time():.3f} s: {e}")
        self._tick += 1
        self._steps += 1
        signals = self._read()
        x = signals["robot_state"]
        if not np.all(np.isfinite(x)):
            return self._physics_failure(f"non-finite robot state at t = {t_next:.3f} s")
        pos = x[:, robot_state.POS]
        dx = pos[:, 0] - self._x_prev[:, robot_state.POS.start]
        v_cap = np.full(N, cfg.reward.v_max) if cfg.reward.v_max > 0 else self._v_des
        R = robot_state.rotations(x[:, robot_state.QUAT])
        rpy = robot_state.rpy_from_rotations(R)
        batch = RewardSignals(dx=dx, dt=CONTROL_DT, v_des=self._v_des, d_max=v_cap * CONTROL_DT,
                              joint_torque=signals["applied_torques"],
                              joint_vel=x[:, robot_state.JOINT_V],
                              prev_joint_vel=self._x_prev[:, robot_state.JOINT_V],
                              contact_forces=signals["contact_forces"], roll_pitch=rpy[:, :2],
                              base_velocity=np.einsum("nji,nj->ni", R, x[:, robot_state.LIN_VEL]),
                              action=a, prev_action=self._prev_action)
        rewards = np.broadcast_to(compute_reward(cfg.reward.weights, batch, cfg.reward)[0],
                                  (N,)).astype(float)
        self._x_prev = x.copy()
        self._prev_action = a
        self._max_x = np.maximum(self._max_x, pos[:, 0])
        self._record(t_next, signals)

        fell_height = pos[:, 2] < cfg.episode.fall_height
        trunk = signals["trunk_contact_force"][:, 0]
        fell_trunk = (cfg.episode.trunk_contact_threshold >= 0) & \
            (trunk > cfg.episode.trunk_contact_threshold)
        terminated = fell_height | fell_trunk
        lane_y = self.fleet.lane_y[self._lane]
        left = ~terminated & (np.abs(pos[:, 1] - lane_y) > self._half_lane)
        timeout = ~terminated & (self._steps >= self._n_steps)
        obs = self._observe_all(signals=signals)
        dones = terminated | left | timeout
        infos = []
        for k in range(N):
            info = {"t": float(self._steps[k]) * CONTROL_DT, "v_des": float(self._v_des[k]),
                    "base_x": float(pos[k, 0]), "action_nonfinite": bool(nonfinite[k])}
            if not self._flat:
                info["gaps_crossed"] = bisect.bisect_left(
                    self.fleet.lanes[self._lane[k]].gap_ends.tolist(), float(self._max_x[k]))
            if dones[k]:
                reason = "fall" if fell_height[k] else "trunk_contact" if fell_trunk[k] else \
                    "left_lane" if left[k] else "time_limit"
                info["termination_reason"] = reason
                info["episode_metrics"] = self.episode_metrics(k, fell=bool(terminated[k]))
                info["TimeLimit.truncated"] = bool(not terminated[k])
                info["terminal_observation"] = obs[k].copy()
            infos.append(info)
        done_idx = np.flatnonzero(dones)
        if done_idx.size:
            for k in done_idx:
                self.reset_infos[k] = self._reset_robot(int(k))
            fresh = np.zeros(N, dtype=bool)
            fresh[done_idx] = True
            obs = self._observe_all(reset=fresh, base=obs)
        return obs, rewards, dones, infos

    def _physics_failure(self, message: str):
        """Every robot's episode ends (truncated, the last observation); all are reset."""
        N = self.num_envs
        last = self._last_obs.copy()
        infos = [{"termination_reason": "physics_error", "physics_error": message,
                  "TimeLimit.truncated": True, "terminal_observation": last[k].copy(),
                  "episode_metrics": self.episode_metrics(k, fell=False)} for k in range(N)]
        self.simulator.Initialize()
        self.reset_infos = [self._reset_robot(k) for k in range(N)]
        obs = self._observe_all(reset=np.ones(N, dtype=bool))
        return obs, np.zeros(N), np.ones(N, dtype=bool), infos

    # ----------------------------------------------------------------------- observation

    def _robot_state(self) -> np.ndarray:
        return self._ports["robot_state"].Eval(self.context).reshape(self.num_envs, -1)

    def _read(self) -> dict:
        N = self.num_envs
        return {name: port.Eval(self.context).reshape(N, -1) for name, port in self._ports.items()}

    def _observe_all(self, signals=None, reset=None, base=None) -> np.ndarray:
        """Observations of every robot (or, with `reset`, of the robots just reset, written
        into `base`): a reset robot's contact forces read zero, as a fresh single env's."""
        rows = np.arange(self.num_envs) if reset is None else np.flatnonzero(reset)
        signals = {name: value[rows] for name, value in
                   (signals if reset is None else self._read()).items()}
        if reset is not None:
            signals["contact_forces"] = np.zeros((rows.size, 4))
        x = signals["robot_state"] = signals["robot_state"].copy()
        x[:, robot_state.POS.start + 1] -= self.fleet.lane_y[self._lane[rows]]
        o = obs_mod.assemble_observations(self.groups, signals, self._prev_action[rows],
                                          self._v_des[rows])
        if self._noise_std.any():
            o = o + np.stack([self._rng[k]["noise"].normal(0.0, 1.0, o.shape[1])
                              for k in rows]) * self._noise_std
        obs = np.empty((self.num_envs, o.shape[1]), np.float32) if base is None else base
        obs[rows] = o
        self._last_obs = obs
        return obs

    # --------------------------------------------------------------------------- metrics

    def _lane_frame(self, x: np.ndarray, lane: int) -> np.ndarray:
        """A robot_state moved from the world onto its lane's frame (the lane centred at y = 0,
        as the single env's terrain)."""
        x = np.array(x, dtype=float)
        x[robot_state.POS.start + 1] -= self.fleet.lane_y[lane]
        return x

    def _gaps(self, k: int) -> list:
        return [] if self._flat else self.fleet.lanes[self._lane[k]].gaps

    def _record(self, t, signals) -> None:
        if not self.config.episode.metrics:
            return
        for k, b in enumerate(self._buffers):
            b["t"].append(float(self._steps[k]) * CONTROL_DT)
            b["robot_state"].append(self._lane_frame(signals["robot_state"][k], self._lane[k]))
            b["applied_torques"].append(signals["applied_torques"][k])
            b["contact_forces"].append(signals["contact_forces"][k])

    def episode_metrics(self, k: int, fell: bool) -> dict | None:
        """Robot k's episode so far (dt_drake.analysis.metrics.episode_metrics), as
        LocomotionEnv.episode_metrics: the reset's sample first."""
        if not self.config.episode.metrics:
            return None
        from dt_drake.analysis.report import metrics_from_logs

        logs = {key: np.asarray(v, dtype=float) for key, v in self._buffers[k].items() if len(v)}
        ahead = [g for g in self._gaps(k) if g[1] >= self._x_start[k]]
        return metrics_from_logs(logs, self._mass[k], ahead, fell=fell,
                                 fall_height=self.config.episode.fall_height)

    # ---------------------------------------------------------------- the rest of VecEnv

    def update_aid(self, key: str, **changes) -> None:
        """The learner's schedule for the aid of training-config key `key` (the curriculum's
        level=k: later resets take lanes of that level)."""
        update_aid(self.aids, self, key, **changes)

    def _set_gap_level(self, level: int, widths) -> None:
        """The curriculum's: later resets draw lanes of `level` (built with `widths`)."""
        if self._levels[level] != [float(widths[0]), float(widths[1])]:
            raise ConfigError(f"curriculum: no lanes of widths U{list(widths)} m at level {level} "
                              f"of this pool (levels {self._levels})")
        self._level = level

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs):
        """update_aid only, once for the whole block (its robots share this env)."""
        if method_name == "update_aid":
            self.update_aid(*method_args, **method_kwargs)
            return [None] * len(list(self._get_indices(indices)))
        raise ConfigError(f"{method_name}: not a method of the batched engine's env (it takes "
                          "update_aid; engine: single runs the others)")

    def get_attr(self, attr_name: str, indices=None):
        value = getattr(self, attr_name)
        return [value] * len(list(self._get_indices(indices)))

    def set_attr(self, attr_name: str, value, indices=None) -> None:
        raise AttributeError(f"set_attr({attr_name!r}): the batched engine's robots share one "
                             "env; set its attributes on the BatchedVecEnv")

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False] * len(list(self._get_indices(indices)))

    def close(self) -> None:
        self._inputs = {}

