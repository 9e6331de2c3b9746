"""Training aids: small typed strategies that shape a training env's episodes (none is in the
paper; evaluation runs none unless asked, e.g. `dt-drake evaluate --random-phases`).

Each aid is one class registered under its training-config key (`AIDS`): a dataclass of its
settings, checked against the env that takes it (`attach`, a ConfigError naming the key), and
hooks the env calls at fixed points of every episode:

    begin(env, start)          reset, before the episode's Diagram is chosen (a restart's snapshot)
    initial_state(env, start)  reset, after the context reset: phases, start x, coupling
    started(env, start)        reset, once the episode's first state is read
    stepped(env, step)         every control step, after its observation
    update(env, **changes)     the learner's schedule (a curriculum level, an assist strength)
    terrain_changed(env)       after the curriculum changed the terrain

`EpisodeStart` carries a reset's draws between the hooks; each aid draws from its own random
stream of the episode, so an aid leaves the other draws of a seed as they are.  The single env
(`LocomotionEnv.use_aids` / `update_aid`) runs every aid; the batched engine (`BatchedVecEnv`)
runs those whose `NOT_BATCHED` is empty and refuses the others by key (`refused_on_batched`).
"""

# No `from __future__ import annotations`: pydrake's typed YAML reads the settings' field types.
import dataclasses as dc
import math
import typing

import numpy as np

from dt_drake.core import gaits
from dt_drake.core.config import ConfigError, require, require_finite
from dt_drake.envs.restarts import RunUpRestarts

# A1 feet reach up to 0.18 m (hip) + 0.17 m (step amplitude and x_off) ahead of or behind the
# base: a start x keeps the front feet on the run-up platform by this margin.
START_MARGIN = 0.35


# --------------------------------------------------------------------------------- settings

@dc.dataclass
class CurriculumConfig:
    """A gap-width curriculum (not in the paper, which trains on U[0.14, 0.20] m from the start):
    episodes draw their widths from `gap_widths[level]`, starting at level 0; the level goes up
    once the mean fraction of gaps crossed over the last `window` episodes reaches
    `promote_at`.  Empty `gap_widths` = off."""

    gap_widths: list[list[float]] = dc.field(default_factory=list)
    promote_at: float = 0.75
    window: int = 100

    def validate(self, prefix: str = "curriculum") -> None:
        for i, level in enumerate(self.gap_widths):
            require(len(level) == 2 and 0 < level[0] <= level[1], f"{prefix}.gap_widths[{i}]",
                    f"needs [min, max] widths with 0 < min <= max, got {level}")
        require(0 < self.promote_at <= 1, f"{prefix}.promote_at", "must lie in (0, 1]")
        require(self.window >= 1, f"{prefix}.window", "must be >= 1")


@dc.dataclass
class RunUpRestartsConfig:
    """Gap terrains, a training aid (not in the paper; dt_drake.envs.restarts): each reset starts,
    with `probability`, from a state a recent training episode of the same worker reached when
    its base passed x ~ U[save_x] m (on the run-up, or among the gaps), so that episode's samples
    go to the gaps instead of the run-up.  Evaluation always starts from a standstill at x = 0.
    0 = off."""

    probability: float = 0.0
    save_x: list[float] = dc.field(default_factory=list)
    # Snapshots kept per worker (the most recent ones).
    capacity: int = 32
    # Control steps the episode must survive past its save line for the snapshot to be kept
    # (0: kept at once; a line among the gaps wants some, or restarts begin in falls).
    confirm_steps: int = 0

    def validate(self, prefix: str = "run_up_restarts") -> None:
        require(0.0 <= self.probability <= 1.0, f"{prefix}.probability", "must lie in [0, 1]")
        require(self.probability == 0.0 or len(self.save_x) == 2, f"{prefix}.save_x",
                f"needs [min, max] when restarts are on, got {self.save_x!r}")
        require(self.capacity >= 1, f"{prefix}.capacity", "must be >= 1")
        require(self.confirm_steps >= 0, f"{prefix}.confirm_steps", "must be >= 0")


@dc.dataclass
class CouplingAssistConfig:
    """A training aid for an env with no coupling (not in the paper): its oscillators are coupled
    with `gait`'s phase biases at w_ij falling linearly from strength[0] at the run's first sample
    to strength[1] at `until` samples (then held), set at each rollout, so the drive first runs
    the gait with the coupling's help and then holds it alone.  Evaluation uses the env config's
    oscillators (no coupling).  gait "" = off.  With `release_before_gap` (m) the coupling holds
    only on the run-up: it is taken off, for the rest of the episode, once the base comes within
    that distance of the first gap's near edge, so the drive meets the gaps uncoupled; with
    `engage_before_gap` (m) it is the other way round: the coupling comes on there and holds
    over the gaps only, so the drive runs the run-up uncoupled."""

    gait: str = ""
    strength: list[float] = dc.field(default_factory=lambda: [1.0, 0.0])
    until: int = 0
    release_before_gap: typing.Optional[float] = None
    engage_before_gap: typing.Optional[float] = None

    def strength_at(self, samples: int) -> float:
        start, end = self.strength
        return float(end if samples >= self.until else
                     start + (end - start) * samples / self.until)

    def validate(self, prefix: str = "coupling_assist") -> None:
        if not self.gait:
            return
        require(self.gait in gaits.COUPLED_GAITS, f"{prefix}.gait",
                f"unknown gait {self.gait!r}; expected one of {', '.join(gaits.COUPLED_GAITS)}")
        require(len(self.strength) == 2, f"{prefix}.strength",
                f"needs [at the start, at `until`], got {self.strength!r}")
        require_finite(list(self.strength), f"{prefix}.strength")
        require(min(self.strength) >= 0, f"{prefix}.strength", f"must be >= 0, got "
                f"{self.strength!r}")
        require(self.until > 0, f"{prefix}.until", f"must be > 0 samples, got {self.until}")
        require(self.release_before_gap is None or self.engage_before_gap is None,
                f"{prefix}.engage_before_gap", "give it or release_before_gap, not both")
        for name in ("release_before_gap", "engage_before_gap"):
            distance = getattr(self, name)
            if distance is not None:
                require_finite([distance], f"{prefix}.{name}")
                require(distance >= 0, f"{prefix}.{name}", f"must be >= 0 m, got {distance}")


# ------------------------------------------------------------------------------------ hooks

@dc.dataclass
class EpisodeStart:
    """One reset's start as the aids shape it."""

    rng: dict  # the episode's random streams, by name
    options: dict  # reset(options=...)
    phases: np.ndarray  # the oscillators' initial phases (the gait's unless an aid draws)
    snapshot: object = None  # a run-up restart's Snapshot (dt_drake.envs.restarts)
    x_shift: float = 0.0  # added to the base's initial x
    drawn: dict = dc.field(default_factory=dict)  # into reset info["randomisation"]


@dc.dataclass
class StepView:
    """What an aid sees of one control step."""

    base_x: float
    applied: np.ndarray  # the action in the drive inputs (after the latency)
    terminated: bool


class Aid:
    """The hooks (module doc); each does nothing unless an aid overrides it."""

    KEY: typing.ClassVar[str] = ""
    # Why the batched engine does not run it; empty: it does.
    NOT_BATCHED: typing.ClassVar[str] = ""

    @classmethod
    def from_setting(cls, value) -> "Aid | None":
        """The aid of a training config's setting, or None where the setting is off."""
        raise NotImplementedError

    def attach(self, env) -> None:
        """Check the aid against `env` (its `config`) and start its own state."""

    def update(self, env, **changes) -> None:
        raise ConfigError(f"{self.KEY}: takes no updates (got {', '.join(changes)})")

    def begin(self, env, start: EpisodeStart) -> None:
        pass

    def initial_state(self, env, start: EpisodeStart) -> None:
        pass

    def started(self, env, start: EpisodeStart) -> None:
        pass

    def stepped(self, env, step: StepView) -> None:
        pass

    def terrain_changed(self, env) -> None:
        pass


AIDS: dict[str, type[Aid]] = {}  # training-config key -> aid class, in the config's order


def register(cls: type[Aid]) -> type[Aid]:
    AIDS[cls.KEY] = cls
    return cls


def from_config(config) -> list[Aid]:
    """The aids a training config (its keys in `AIDS`) turns on, in the registry's order."""
    aids = [cls.from_setting(getattr(config, key)) for key, cls in AIDS.items()]
    return [a for a in aids if a is not None]


def refused_on_batched(aids) -> list[tuple[str, str]]:
    """(key, why) of every aid the batched engine does not run."""
    return [(a.KEY, a.NOT_BATCHED) for a in aids if a.NOT_BATCHED]


def update_aid(aids, env, key: str, **changes) -> None:
    """Pass the learner's schedule (`changes`, e.g. level=2) to the aid of training-config key
    `key` among `aids`, the env `env` runs; ConfigError when it runs none of that key."""
    for aid in aids:
        if aid.KEY == key:
            aid.update(env, **changes)
            return
    raise ConfigError(f"{key}: this env runs no such training aid "
                      f"(it runs: {', '.join(a.KEY for a in aids) or 'none'})")


def _gap_terrain(env, key: str, what: str) -> None:
    if env.config.scenario.terrain.kind == "flat":
        raise ConfigError(f"{key}: this env's terrain has no {what}")


# ------------------------------------------------------------------------------------- aids

@register
@dc.dataclass
class GapCurriculum(Aid):
    """`CurriculumConfig` in an env: `update(level=k)` moves the next episodes to
    gap_widths[k] (the learner's `dt_drake.training.train.GapCurriculum` decides when).  The
    single env rebuilds its terrains at the new widths; the batched engine's pool holds lanes of
    every level, and later resets take lanes of level k."""

    KEY: typing.ClassVar[str] = "curriculum"
    settings: CurriculumConfig

    @classmethod
    def from_setting(cls, value: CurriculumConfig):
        return cls(value) if value.gap_widths else None

    @property
    def levels(self) -> list[list[float]]:
        return [[float(a), float(b)] for a, b in self.settings.gap_widths]

    def attach(self, env) -> None:
        _gap_terrain(env, "curriculum.gap_widths", "gaps")
        self.settings.validate("curriculum")

    def update(self, env, level: int) -> None:
        level = int(level)
        if not 0 <= level < len(self.levels):
            raise ConfigError(f"curriculum: no level {level} (levels 0-{len(self.levels) - 1})")
        env._set_gap_level(level, self.levels[level])


@register
@dc.dataclass
class StartXRange(Aid):
    """Gap terrains: each episode starts the robot at base x ~ U[low, high] m on the run-up
    instead of x = 0, i.e. with a run-up of run_up - x (episodes meet the gaps sooner, so fewer
    samples go to the run-up).  The front feet stay on the run-up platform: high <= run_up -
    START_MARGIN, low >= the platform's start + START_MARGIN.  Draws from the "start" stream."""

    KEY: typing.ClassVar[str] = "start_x_range"
    low: float
    high: float

    @classmethod
    def from_setting(cls, value):
        return cls(*value) if value else None

    def attach(self, env) -> None:
        _gap_terrain(env, self.KEY, "run-up")
        terrain = env.config.scenario.terrain
        low, high = float(self.low), float(self.high)
        if not (math.isfinite(low) and math.isfinite(high) and low <= high):
            raise ConfigError(f"{self.KEY}: needs finite [low, high] with low <= high, got "
                              f"[{low}, {high}]")
        if high > terrain.run_up - START_MARGIN or low < terrain.start_x + START_MARGIN:
            raise ConfigError(f"{self.KEY}: [{low}, {high}] m: the robot must start on the "
                              f"run-up, within [{terrain.start_x + START_MARGIN:g}, "
                              f"{terrain.run_up - START_MARGIN:g}] m")

    def initial_state(self, env, start: EpisodeStart) -> None:
        start.x_shift += float(start.rng["start"].uniform(self.low, self.high))


@register
@dc.dataclass
class RunUpRestartsAid(Aid):
    """`RunUpRestartsConfig` in a single env (dt_drake.envs.restarts): a reset without options
    restarts, with the probability, from a kept snapshot; a standard episode saves one when its
    base first passes its save line and keeps it once it survives confirm_steps more steps.
    Reset info "restart_time" is the snapshot's time (None: a standard episode)."""

    KEY: typing.ClassVar[str] = "run_up_restarts"
    NOT_BATCHED: typing.ClassVar[str] = (
        "a snapshot is a whole Diagram context, and the batched engine's robots share one")
    settings: RunUpRestartsConfig

    @classmethod
    def from_setting(cls, value: RunUpRestartsConfig):
        return cls(value) if value.probability else None

    def attach(self, env) -> None:
        _gap_terrain(env, self.KEY, "run-up")
        s = self.settings
        save_x = s.save_x if len(s.save_x) == 2 else (math.nan, math.nan)
        self.buffer = RunUpRestarts(s.probability, save_x, s.capacity, s.confirm_steps)
        r = env.config.randomisation
        drawn = [name for name in ("friction", "added_base_mass", "base_com_offset",
                                   "pd_gain_scale") if getattr(r, name)]
        if drawn:  # a snapshot carries its episode's drawn dynamics
            raise ConfigError(f"{self.KEY}: not with dynamics randomisation ({', '.join(drawn)})")
        self.save_line = self.pending = None

    def begin(self, env, start: EpisodeStart) -> None:
        self.save_line = self.pending = None
        if not start.options:
            start.snapshot = self.buffer.choose(start.rng["restart"], env._built)

    def started(self, env, start: EpisodeStart) -> None:
        if start.snapshot is None:
            self.save_line = self.buffer.save_line(start.rng["restart"])

    def stepped(self, env, step: StepView) -> None:
        if step.terminated:
            return
        if self.save_line is not None and step.base_x >= self.save_line:
            # Kept once the episode has survived confirm_steps more control steps (at once for
            # 0: the check below follows in the same step).
            self.pending = (env._snapshot(step.applied), env._step + self.buffer.confirm_steps)
            self.save_line = None
        if self.pending is not None and env._step >= self.pending[1]:
            self.buffer.add(self.pending[0])
            self.pending = None

    def terrain_changed(self, env) -> None:
        self.buffer.clear()


@register
@dc.dataclass
class RandomPhases(Aid):
    """This share of the episodes starts the oscillators at phases ~ U[0, 2 pi) each, not the
    gait's pattern (reset info "randomisation": "initial_phases"), so a drive with no coupling
    meets phase relations far from the trot it otherwise starts in.  A restart keeps its
    snapshot's phases.  Draws from the "cpg" stream, before the initial amplitudes."""

    KEY: typing.ClassVar[str] = "random_phase_share"
    share: float

    @classmethod
    def from_setting(cls, value):
        return cls(float(value)) if value else None

    def attach(self, env) -> None:
        if not 0.0 <= float(self.share) <= 1.0:
            raise ConfigError(f"{self.KEY}: must be in [0, 1], got {self.share}")

    def initial_state(self, env, start: EpisodeStart) -> None:
        rng = start.rng["cpg"]
        if start.snapshot is None and self.share and rng.uniform() < self.share:
            start.phases = rng.uniform(0.0, 2 * np.pi, 4)
            start.drawn["initial_phases"] = start.phases


@register
@dc.dataclass
class CouplingAssist(Aid):
    """`CouplingAssistConfig` in a single env with no coupling: from the next reset on its
    oscillators are coupled with the gait's phase biases at w_ij = the strength the learner's
    schedule last sent (`update(strength=w)`; strength[0] until then), 0 = uncoupled.  With
    release_before_gap the coupling comes off for the rest of an episode once the base is that
    close to the first gap's near edge; with engage_before_gap it comes on there instead."""

    KEY: typing.ClassVar[str] = "coupling_assist"
    NOT_BATCHED: typing.ClassVar[str] = (
        "the batched engine's robots share one oscillator network, whose coupling cannot follow "
        "each robot's episode")
    settings: CouplingAssistConfig

    @classmethod
    def from_setting(cls, value: CouplingAssistConfig):
        return cls(value) if value.gait else None

    @classmethod
    def fixed(cls, gait: str, strength: float, release_before_gap=None, engage_before_gap=None):
        """An assist held at `strength` (a probe's, a test's); its settings are validated."""
        settings = CouplingAssistConfig(gait, [float(strength)] * 2, 1, release_before_gap,
                                        engage_before_gap)
        settings.validate()
        return cls(settings)

    def attach(self, env) -> None:
        s = self.settings
        s.validate(self.KEY)
        gait = env.config.scenario.cpg.gait
        if gait != "none":
            raise ConfigError(f"{self.KEY}: this env's oscillators are already coupled "
                              f"(scenario.cpg.gait = {gait}); it assists a drive with no coupling")
        self.rule = None
        for name in ("release_before_gap", "engage_before_gap"):
            if getattr(s, name) is not None:
                _gap_terrain(env, f"{self.KEY}.{name}", "gaps")
                self.rule = (name, float(getattr(s, name)))
        self.engage = self.rule is not None and self.rule[0] == "engage_before_gap"
        self._set_strength(s.strength_at(0))
        self.switch = None  # this episode's (base x, coupling from there); None: done

    def _set_strength(self, strength: float) -> None:
        strength = float(strength)
        if not (math.isfinite(strength) and strength >= 0):
            raise ConfigError(f"{self.KEY}.strength: must be finite and >= 0, got {strength}")
        self.coupling = (self.settings.gait, strength) if strength > 0 else ("none", 0.0)

    def update(self, env, strength: float) -> None:
        """The next resets' strength (the running episode keeps its own)."""
        self._set_strength(strength)

    def initial_state(self, env, start: EpisodeStart) -> None:
        env._set_coupling(env._sim, ("none", 0.0) if self.engage else self.coupling)

    def started(self, env, start: EpisodeStart) -> None:
        gaps = env._sim.gaps
        self.switch = None
        if self.rule is not None and self.coupling[1] > 0 and len(gaps):
            self.switch = (gaps[0][0] - self.rule[1],
                           self.coupling if self.engage else ("none", 0.0))
        self._switch_at(env, env._x_start)

    def stepped(self, env, step: StepView) -> None:
        self._switch_at(env, step.base_x)

    def _switch_at(self, env, base_x: float) -> None:
        """Once the base reaches a run-up-only or gaps-only assist's line, take the coupling off
        or put it on for the rest of the episode; the next reset starts it over."""
        if self.switch is not None and base_x >= self.switch[0]:
            env._set_coupling(env._sim, self.switch[1])
            self.switch = None
