"""`EnvConfig`: the typed configuration of the gymnasium environments
(paper Methods, Supplementary S.1-S.2).

One YAML file (loaded with `dt_drake.core.scenario.load_scenario(path, overrides, schema=...)`) holds

    scenario:      the embedded `dt_drake.core.scenario.Scenario` (plant, CPG, pattern, PD, terrain)
    action:        ranges of mu, omega, x_off and the flat-terrain omega upper bound f(v_des)
    observation:   the feature groups (dt_drake.task.observations)
    reward:        term weights (dt_drake.task.rewards) and term options
    episode:       length, termination, v_des, terrain reseeding, metrics
    randomisation: domain randomisation, everything off by default

Every default is the paper's value for the environment's task; the two tasks differ only in their
defaults: `EnvConfig` is gap crossing (dt_drake/GapCrossing-v0), `FlatTerrainEnvConfig` flat-terrain
trotting (dt_drake/FlatTerrain-v0) and `FlatWalkEnvConfig` flat-terrain walking (the same id with
gait="walk").
(No `from __future__ import annotations` here: pydrake's yaml_load_typed needs real types.)
Mappings (reward.weights, randomisation.observation_noise) are merged with the defaults, so a file
changes only the keys it names; a weight of 0 disables a term.
"""


import dataclasses as dc

from dt_drake.core import a1
from dt_drake.core.config import ConfigError, CpgConfig, PatternConfig, require, require_finite
from dt_drake.core.scenario import Scenario
from dt_drake.core.terrain import TerrainConfig

from dt_drake.core.rates import CONTROL_DT  # policy at 100 Hz (Supplementary S.1)
NONFINITE_MODES = ("zero", "raise")
POWER_MODES = ("power", "abs_power", "paper_formula")

# The env's pattern formation: L_step(r) = step_length * r with the paper's amplitude law r -> mu
# (eq. 2) and mu in [0.5, 4].  The core default 0.05 m makes the foot amplitude reach 0.2 m at
# mu = 4, and IK then has to project the target (unreachable on 10 % of the cycle at mu = 3, 21 % at
# mu = 4, with x_off = +-0.07 m).  0.025 m keeps L_step r in [0.0125, 0.10] m over the whole action
# box, fully reachable: the official code's largest step amplitude, 0.1 m.  Measured with a
# constant drive from the trot phases (no coupling, 2 s, this env): at 0.025 m, mu = 1 / 2.25 with
# omega = 20 rad/s walks 0.20 / 0.39 m/s and only mu = 4 (0.1 m) falls; at 0.05 m every
# mu >= 2.25 falls, i.e. two thirds of the mu range would be unusable.  (The authors' Isaac Gym
# code, CPG.py, targets r -> sqrt(mu) with mu in [1, 16], kept available as
# scenario.cpg.amplitude_target = sqrt_mu, and maps r in [1, 4] to L_step = 0.03 (r - 1) / 3,
# 0 to 0.03 m: a form that step_length * r does not take.)
ENV_STEP_LENGTH = 0.025


def _range(values, key: str, *, allow_empty: bool = True, lower: float | None = None) -> None:
    if not values and allow_empty:
        return
    require(len(values) == 2, key, f"needs [min, max], got {values!r}")
    require_finite(list(values), key)
    require(values[0] <= values[1], key, f"min must be <= max, got {values!r}")
    if lower is not None:
        require(values[0] >= lower, key, f"must be >= {lower}, got {values!r}")


@dc.dataclass
class ActionConfig:
    """Policy output a in [-b, b]^n (b = 1 / `scale`), clipped, then u = clip(scale * a, -1, 1)
    and scale(u, lo, hi) = lo + (u + 1)(hi - lo) / 2.

    a = [mu (4), omega (4), x_off (4)] with `x_offset: true` (gap crossing, R^12), else [mu, omega]
    (flat terrain, R^8, x_off = 0).  Legs FR, FL, RR, RL in each block.
    """

    # Intrinsic amplitude range (paper: mu in [0.5, 4]).
    mu_range: list[float] = dc.field(default_factory=lambda: [0.5, 4.0])
    # Intrinsic frequency range, rad/s (gap crossing: [0, 40]).
    omega_range: list[float] = dc.field(default_factory=lambda: [0.0, 40.0])
    # Flat terrain: [omega_max1, omega_max2]; when given, omega's upper bound is
    # f(v_des) = (omega_max2 - omega_max1) / (v_max - v_min) * (v_des - v_min) + omega_max1 over
    # episode.v_des_range, replacing omega_range[1].  Empty: omega_range[1] is used.
    omega_max_schedule: list[float] = dc.field(default_factory=list)
    # Whether x_off is part of the action (gap crossing) or held at 0 (flat terrain).
    x_offset: bool = True
    # x_off range, m (paper: [-7, 7] cm).
    x_offset_range: list[float] = dc.field(default_factory=lambda: [-0.07, 0.07])
    # The policy's raw output a is multiplied by this before the [-1, 1] clip, and the action
    # space is [-1 / scale, 1 / scale] (beyond it the clip saturates anyway, and SB3 clips its
    # samples to the space, which at [-1, 1] would leave only [-scale, scale] of the range).
    # 1 = the paper's a in [-1, 1]; the official Isaac code's control.action_scale is 0.25.
    scale: float = 1.0
    # Non-finite action entries: "zero" replaces them by 0 (mid-range) and sets
    # info["action_nonfinite"]; "raise" raises ValueError.
    nonfinite: str = "zero"

    @property
    def size(self) -> int:
        return 12 if self.x_offset else 8

    def validate(self, prefix: str = "action") -> None:
        _range(self.mu_range, f"{prefix}.mu_range", allow_empty=False)
        require(self.mu_range[0] > 0, f"{prefix}.mu_range", "mu must be > 0")
        _range(self.omega_range, f"{prefix}.omega_range", allow_empty=False)
        if self.omega_max_schedule:
            require(len(self.omega_max_schedule) == 2, f"{prefix}.omega_max_schedule",
                    f"needs [omega_max1, omega_max2], got {self.omega_max_schedule!r}")
            require_finite(list(self.omega_max_schedule), f"{prefix}.omega_max_schedule")
            require(min(self.omega_max_schedule) >= self.omega_range[0],
                    f"{prefix}.omega_max_schedule", "must be >= omega_range[0]")
        _range(self.x_offset_range, f"{prefix}.x_offset_range", allow_empty=False)
        require_finite(self.scale, f"{prefix}.scale")
        require(self.scale > 0, f"{prefix}.scale", f"must be > 0, got {self.scale}")
        require(self.nonfinite in NONFINITE_MODES, f"{prefix}.nonfinite",
                f"expected one of {NONFINITE_MODES}, got {self.nonfinite!r}")


# Canonical blind observation (paper Methods "Blind (Flat Terrain) Observation").
BLIND = ["blind"]


@dc.dataclass
class ObservationConfig:
    """Feature groups (names or macros of dt_drake.task.observations.GROUPS / MACROS).

    The observation is the concatenation of the groups in the registry's canonical order, whatever
    the order listed here (so two configs with the same groups give the same layout).
    """

    groups: list[str] = dc.field(default_factory=lambda: ["blind", "feet_gap_distances"])

    def validate(self, prefix: str = "observation") -> None:
        from dt_drake.task.observations import resolve_groups

        try:
            resolve_groups(self.groups)
        except ValueError as e:
            raise ConfigError(f"{prefix}.groups: {e}") from None


def _gap_weights() -> dict[str, float]:
    # r2 with Table S.2, reward case 19 (viability high, CoT low, peak force low): the case with the
    # highest success rate (Results, "Emergence of Gait Transitions").
    return {"forward_progress": 8.0, "peak_contact_force": -0.0001, "power": -0.00001,
            "base_orientation": -0.25}


def _flat_weights() -> dict[str, float]:
    # r1 with Table S.2 (alpha_1..4,flat).
    return {"forward_progress": 0.03, "velocity_tracking": 0.03, "power": -0.00001,
            "base_orientation": -0.02}


@dc.dataclass
class RewardConfig:
    """Reward = sum over terms of weight * term (dt_drake.task.rewards); weight 0 skips a term."""

    weights: dict[str, float] = dc.field(default_factory=_gap_weights)
    # Forward-progress clip d_max = v_max * dt_control.  0 (default) uses the episode's v_des: the
    # paper limits the gap-crossing reward "by setting the desired forward velocity to 1 m/s"
    # (d_max = 0.01 m); the official code used v_max = 1.2 m/s.
    v_max: float = 0.0
    # Forward progress past the clip: min(dx, d_max) - overspeed_slope * max(0, dx - d_max), so
    # progress beyond d_max costs.  0 = the paper's plain clip; the official Isaac code's
    # locomotion_distance uses 0.13.
    overspeed_slope: float = 0.0
    # exp(-|v_des - v|^2 / velocity_tracking_scale) (Supplementary S.2: 0.25).
    velocity_tracking_scale: float = 0.25
    # F_c,max of the peak-force term, N (Supplementary S.2: 180 N).
    contact_force_threshold: float = a1.PEAK_FORCE_THRESHOLD
    # "power" = |tau . q_dot| (default: what the text calls the term and what both official codes
    # compute), "abs_power" = sum_j |tau_j q_dot_j| (the CoT metric's power), "paper_formula" =
    # |tau . (q_dot^t - q_dot^(t-1))| as printed in Supplementary S.2 (q_dot at control steps).
    power_mode: str = "power"

    def validate(self, prefix: str = "reward") -> None:
        from dt_drake.task.rewards import TERMS

        for name, w in self.weights.items():
            require(name in TERMS, f"{prefix}.weights.{name}",
                    f"unknown reward term; known terms: {', '.join(TERMS)}")
            require_finite(w, f"{prefix}.weights.{name}")
        for name in ("v_max", "overspeed_slope", "velocity_tracking_scale",
                     "contact_force_threshold"):
            require_finite(getattr(self, name), f"{prefix}.{name}")
        require(self.v_max >= 0, f"{prefix}.v_max", "must be >= 0 (0 = use v_des)")
        require(self.overspeed_slope >= 0, f"{prefix}.overspeed_slope", "must be >= 0")
        require(self.velocity_tracking_scale > 0, f"{prefix}.velocity_tracking_scale",
                "must be > 0")
        require(self.power_mode in POWER_MODES, f"{prefix}.power_mode",
                f"expected one of {POWER_MODES}, got {self.power_mode!r}")


@dc.dataclass
class EpisodeConfig:
    """Episode semantics."""

    # Episode length, s (10 s = the EPFL course code, the base of the paper's PyBullet experiments;
    # the official Isaac code uses 20 s).  The time limit is reported as `truncated`.
    duration: float = 10.0
    # Fall: base below this height terminates (paper Methods "Training ... Gap Crossing": 15 cm).
    fall_height: float = a1.FALL_HEIGHT
    # Fall on the body: trunk normal contact force above this (N) terminates; < 0 disables.
    trunk_contact_threshold: float = a1.CONTACT_THRESHOLD
    # v_des ~ U[v_min, v_max] at each reset (gap crossing: 1 m/s).
    v_des_range: list[float] = dc.field(default_factory=lambda: [1.0, 1.0])
    # A fixed commanded speed (m/s) for every episode instead of the draw (evaluating a policy
    # at chosen speeds, also outside its range); 0 = draw from v_des_range.  The omega bound
    # f(v_des) stays the one of v_des_range's schedule.
    v_des: float = 0.0
    # Terrain reseeding (gap / stepping-stone terrains; flat terrain is built once).  0: a fresh
    # terrain seed (31-bit, from the reset's RNG) at every reset -- the widths are redrawn every
    # episode as in the paper, at the price of rebuilding the Diagram (~20 ms) unless the seed is in
    # the cache.  N > 0: the seed is scenario.terrain.seed + k, k ~ U{0..N-1}: a fixed set of N
    # terrains, no rebuild once they are all cached.  pydrake does not free a replaced Diagram
    # (plant + Python systems, about 0.7 MB each, measured), so long training runs should use a
    # pool no larger than terrain_cache_size (training/configs/gap_crossing.yaml: 100 and 100).
    terrain_pool: int = 0
    # Built Diagrams (with their Simulator) kept, least recently used evicted (~1.5 MB each).
    terrain_cache_size: int = 8
    # Keep per-step buffers and put dt_drake.analysis.metrics.episode_metrics in the final info.
    metrics: bool = True
    # Also pull the DCM estimator each step for the lateral DCM offset metric (costs ~0.1 ms/step).
    metrics_dcm: bool = False

    def validate(self, prefix: str = "episode") -> None:
        for name in ("duration", "fall_height", "trunk_contact_threshold"):
            require_finite(getattr(self, name), f"{prefix}.{name}")
        require(self.duration >= CONTROL_DT, f"{prefix}.duration",
                f"must be >= one control step ({CONTROL_DT} s), got {self.duration}")
        _range(self.v_des_range, f"{prefix}.v_des_range", allow_empty=False)
        require_finite(self.v_des, f"{prefix}.v_des")
        require(self.v_des >= 0, f"{prefix}.v_des",
                f"must be >= 0 m/s (0: drawn), got {self.v_des}")
        require(self.terrain_pool >= 0, f"{prefix}.terrain_pool", "must be >= 0")
        require(self.terrain_cache_size >= 1, f"{prefix}.terrain_cache_size", "must be >= 1")


@dc.dataclass
class RandomisationConfig:
    """Domain randomisation; every entry off by default.  Ranges are [min, max] (empty = off); each
    value is drawn at reset from the episode's seed, so a seeded reset stays reproducible.
    """

    # Foot-ground Coulomb friction mu ~ U[min, max]: every collision geometry gets mu (so Drake's
    # 2ab/(a+b) combination is mu), changed in the context (SceneGraph.AssignRole, no rebuild).
    friction: list[float] = dc.field(default_factory=list)
    # Mass added to the trunk, kg ~ U[min, max] (RigidBody.SetMass in the context).
    added_base_mass: list[float] = dc.field(default_factory=list)
    # Trunk CoM offset, m: each axis ~ U[-v, v] for v in [x, y, z] (empty = off).
    base_com_offset: list[float] = dc.field(default_factory=list)
    # Motor strength: Kp and Kd of every joint scaled by s ~ U[min, max].
    pd_gain_scale: list[float] = dc.field(default_factory=list)
    # Gaussian observation noise, {group name: std} (per entry of that group).
    observation_noise: dict[str, float] = dc.field(default_factory=dict)
    # Action latency in whole control steps ~ U{min..max} (integers).
    action_latency_steps: list[int] = dc.field(default_factory=list)
    # Pushes: horizontal force on the trunk, magnitude ~ U[min, max] N, random direction, held for
    # push_duration s, the next one push_interval ~ U[min, max] s later (the first one too).
    push_force: list[float] = dc.field(default_factory=list)
    push_interval: list[float] = dc.field(default_factory=lambda: [1.0, 3.0])
    push_duration: float = 0.1

    def validate(self, prefix: str = "randomisation") -> None:
        _range(self.friction, f"{prefix}.friction", lower=0.0)
        _range(self.added_base_mass, f"{prefix}.added_base_mass")
        if self.base_com_offset:
            require(len(self.base_com_offset) == 3, f"{prefix}.base_com_offset",
                    f"needs [x, y, z] half-ranges, got {self.base_com_offset!r}")
            require_finite(list(self.base_com_offset), f"{prefix}.base_com_offset")
            require(min(self.base_com_offset) >= 0, f"{prefix}.base_com_offset", "must be >= 0")
        _range(self.pd_gain_scale, f"{prefix}.pd_gain_scale", lower=0.0)
        for name, std in self.observation_noise.items():
            require_finite(std, f"{prefix}.observation_noise.{name}")
            require(std >= 0, f"{prefix}.observation_noise.{name}", "must be >= 0")
        if self.action_latency_steps:
            _range(self.action_latency_steps, f"{prefix}.action_latency_steps", lower=0)
        _range(self.push_force, f"{prefix}.push_force", lower=0.0)
        _range(self.push_interval, f"{prefix}.push_interval", allow_empty=False)
        require(self.push_interval[0] > 0, f"{prefix}.push_interval", "must be > 0")
        require_finite(self.push_duration, f"{prefix}.push_duration")
        require(self.push_duration >= 0, f"{prefix}.push_duration", "must be >= 0")


def gap_scenario() -> Scenario:
    """The gap-crossing scenario: gaps terrain, no coupling (w_ij = 0), the env's step length.

    landing_length 15 m: at up to 1.5 m/s the robot does not run off the terrain's end within a
    10 s episode (the core default is 5 m).
    """
    return Scenario(
        cpg=CpgConfig(gait="none"),
        pattern=PatternConfig(step_length=ENV_STEP_LENGTH),
        terrain=TerrainConfig(kind="gaps", landing_length=15.0),
    )


def flat_scenario(gait: str = "trot") -> Scenario:
    """Flat terrain with the walk or trot phase coupling (w_ij = 1)."""
    return Scenario(
        cpg=CpgConfig(gait=gait),
        pattern=PatternConfig(step_length=ENV_STEP_LENGTH),
        terrain=TerrainConfig(kind="flat"),
    )


@dc.dataclass
class EnvConfig:
    """Gap crossing (dt_drake/GapCrossing-v0): a = [mu, omega, x_off] in R^12, r2 case 19,
    blind + all-feet gap distances (Fig. 5 case 1), v_des = 1 m/s."""

    scenario: Scenario = dc.field(default_factory=gap_scenario)
    action: ActionConfig = dc.field(default_factory=ActionConfig)
    observation: ObservationConfig = dc.field(default_factory=ObservationConfig)
    reward: RewardConfig = dc.field(default_factory=RewardConfig)
    episode: EpisodeConfig = dc.field(default_factory=EpisodeConfig)
    randomisation: RandomisationConfig = dc.field(default_factory=RandomisationConfig)

    def validate(self) -> None:
        self.scenario.validate()
        self.action.validate()
        self.observation.validate()
        self.reward.validate()
        self.episode.validate()
        self.randomisation.validate()
        if self.action.omega_max_schedule:
            lo, hi = self.episode.v_des_range
            require(hi > lo
                    or self.action.omega_max_schedule[0] == self.action.omega_max_schedule[1],
                    "action.omega_max_schedule",
                    "needs episode.v_des_range with v_max > v_min (or equal omega_max values)")

    @property
    def action_size(self) -> int:
        return self.action.size


def _flat_action(gait: str = "trot") -> ActionConfig:
    schedule = [23.0, 60.0] if gait == "walk" else [30.0, 70.0]
    return ActionConfig(omega_range=[0.0, schedule[1]], omega_max_schedule=schedule,
                        x_offset=False)


@dc.dataclass
class FlatTerrainEnvConfig(EnvConfig):
    """Flat terrain (dt_drake/FlatTerrain-v0), trot by default: a = [mu, omega] in R^8 with
    omega in [0, f(v_des)] (30 -> 70 rad/s over v_des in [0.9, 2.1] m/s), r1, blind observation."""

    scenario: Scenario = dc.field(default_factory=flat_scenario)
    action: ActionConfig = dc.field(default_factory=_flat_action)
    observation: ObservationConfig = dc.field(default_factory=lambda: ObservationConfig(BLIND[:]))
    reward: RewardConfig = dc.field(default_factory=lambda: RewardConfig(weights=_flat_weights()))
    episode: EpisodeConfig = dc.field(
        default_factory=lambda: EpisodeConfig(v_des_range=[0.9, 2.1]))


@dc.dataclass
class FlatWalkEnvConfig(FlatTerrainEnvConfig):
    """Flat-terrain walking (gym.make("dt_drake/FlatTerrain-v0", gait="walk")): walk coupling,
    v_des in [0.3, 1.0] m/s, omega_max 23 -> 60 rad/s (Methods "Normal Gait on Flat Terrain")."""

    scenario: Scenario = dc.field(default_factory=lambda: flat_scenario("walk"))
    action: ActionConfig = dc.field(default_factory=lambda: _flat_action("walk"))
    episode: EpisodeConfig = dc.field(
        default_factory=lambda: EpisodeConfig(v_des_range=[0.3, 1.0]))


def omega_upper_bound(action: ActionConfig, v_des: float, v_des_range) -> float:
    """f(v_des) of Methods "Normal Gait on Flat Terrain", or omega_range[1] without a schedule."""
    if not action.omega_max_schedule:
        return float(action.omega_range[1])
    w1, w2 = action.omega_max_schedule
    v_min, v_max = v_des_range
    if v_max == v_min:
        return float(w1)
    return float((w2 - w1) / (v_max - v_min) * (v_des - v_min) + w1)


# The registered env ids (dt_drake.envs registers them) and the schema of each one's env.yaml.
GAP_CROSSING_ID = "dt_drake/GapCrossing-v0"
FLAT_TERRAIN_ID = "dt_drake/FlatTerrain-v0"
ENV_IDS = (GAP_CROSSING_ID, FLAT_TERRAIN_ID)


def env_config_schema(env_id: str):
    """The schema of an `env_id` run's env.yaml (a flat walk run's file is a FlatTerrainEnvConfig
    too: its gait, ranges and schedule are all written out)."""
    schemas = {GAP_CROSSING_ID: EnvConfig, FLAT_TERRAIN_ID: FlatTerrainEnvConfig}
    require(env_id in schemas, "env_id",
            f"unknown env id {env_id!r}; expected one of {', '.join(ENV_IDS)}")
    return schemas[env_id]


__all__ = ["CONTROL_DT", "GAP_CROSSING_ID", "FLAT_TERRAIN_ID", "ENV_IDS", "env_config_schema",
           "ActionConfig", "ObservationConfig", "RewardConfig", "EpisodeConfig",
           "RandomisationConfig", "EnvConfig", "FlatTerrainEnvConfig", "FlatWalkEnvConfig",
           "omega_upper_bound", "gap_scenario", "flat_scenario", "ENV_STEP_LENGTH"]
