"""Terrain: the typed configuration and the geometry (`TerrainMap`); its registration in a plant is
`dt_drake.builders.plant.add_terrain_to_plant`.

`TerrainMap` is the single source of truth for the terrain geometry: the plant's collision boxes,
the gap sensor, the rewards and the metrics all ask it, so they cannot disagree.

Geometry (world frame, x = direction of travel, z up; the robot starts at x = 0):

* ``flat``: a half-space with its surface at z = 0.
* ``gaps`` (paper Results "Emergence of Gait Transitions in Gap Crossing Scenarios" and Methods
  "Training Locomotion Policies for Gap Crossing Scenarios"): a run-up platform from ``start_x`` to
  ``run_up``, then ``num_gaps`` gaps of width U[gap_width_min, gap_width_max] separated by platforms
  of ``platform_length``, then a landing platform of ``landing_length``.  Platforms are boxes of
  height ``depth`` with their top at z = 0 and span ``lateral_width`` in y; a floor half-space lies
  at z = -depth, so a foot in a gap falls ``depth`` and the base drops below the fall height.
  ``num_series`` > 1 repeats the gap series, separated by flat platforms of ``series_spacing``
  (the paper's "two series of 6 consecutive gaps" test set, Fig. 4 caption).
* ``stepping_stones`` (paper Fig. 8-b, "Locomotion across small stepping stones", Isaac Gym): as
  ``gaps``, but each intermediate platform is a row of square stones of side ``platform_length``
  separated laterally by ``stone_gap_y``, with a lateral gap on the centre line y = 0 so that the
  A1's feet (|y| ~ 0.13 m) land on stones.

Conventions: platform intervals are closed ([x0, x1] counts as platform, so a gap edge point is on
the platform); a gap is the open interval (x_start, x_end).  Heights are 0 on a platform and the
floor height (-depth) elsewhere, including beyond the terrain's ends and outside ``lateral_width``.
"""


import bisect
import dataclasses as dc
import math
from typing import NamedTuple, Optional

import numpy as np

from dt_drake.core.config import require

TERRAIN_KINDS = ("flat", "gaps", "stepping_stones")
SURFACE_TOP = 0.0




def _finite(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


@dc.dataclass
class TerrainConfig:
    """Terrain parameters (loadable with pydrake.common.yaml.yaml_load_typed)."""

    # "flat" | "gaps" | "stepping_stones".
    kind: str = "gaps"
    # x of the near edge of the first gap; the robot starts at x = 0.  3 m is the official
    # Isaac terrain's run-up (the paper gives none).
    run_up: float = 3.0
    # Where the run-up platform begins (behind the robot's start at x = 0).
    start_x: float = -1.0
    # Gaps per series: 4 in the paper's PyBullet training and observation study (Methods "Training
    # ... Gap Crossing": "4 randomized gaps"); the test sets use 4, 6 + 6 and 8.
    num_gaps: int = 4
    # Gap width ~ U[0.14, 0.20] m during training and test (Methods "Training ... Gap Crossing").
    gap_width_min: float = 0.14
    gap_width_max: float = 0.20
    # Explicit gap widths (m), in travel order; when non-empty they override the random draw and
    # num_gaps (the gap count per series is len(widths)).  The hardware scenario (Results "Hardware
    # Experimental Results") is [0.30, 0.21, 0.18, 0.14].
    widths: list[float] = dc.field(default_factory=list)
    # Contact surface between gaps: 14 cm (Methods "Training ... Gap Crossing").
    platform_length: float = 0.14
    # Explicit lengths of the platforms between the gaps of a series (m), one per pair of
    # consecutive `widths` (len(widths) - 1); empty = platform_length for each.  The official
    # Isaac tile's strips are not all alike (training/configs/gap_crossing_official.yaml).
    platform_lengths: list[float] = dc.field(default_factory=list)
    # Flat platform after the last gap.
    landing_length: float = 5.0
    # Gap depth = platform box height; the floor half-space is at z = -depth.  The paper gives no
    # value; 0.5 m makes a foot in a gap a fall (official Isaac terrain: 0.7 m).
    depth: float = 0.5
    # Extent of the platforms in y, centred on y = 0.
    lateral_width: float = 2.0
    # Coulomb friction of every terrain surface (static = dynamic).
    friction: float = 0.8
    # Seed of the gap-width draw (numpy default_rng).
    seed: int = 0
    # Number of gap series and the flat platform length between two series.
    num_series: int = 1
    series_spacing: float = 2.0
    # Stepping stones only: lateral gap between two stones of a row.
    stone_gap_y: float = 0.06

    def validate(self, prefix: str = "terrain") -> None:
        require(self.kind in TERRAIN_KINDS, f"{prefix}.kind",
                 f"unknown kind {self.kind!r}; expected one of {', '.join(TERRAIN_KINDS)}")
        for name in ("run_up", "start_x", "gap_width_min", "gap_width_max", "platform_length",
                     "landing_length", "depth", "lateral_width", "friction", "series_spacing",
                     "stone_gap_y"):
            value = getattr(self, name)
            require(_finite(value), f"{prefix}.{name}", f"must be a finite number, got {value!r}")
        for name in ("gap_width_min", "gap_width_max", "stone_gap_y"):
            value = getattr(self, name)
            require(value >= 0, f"{prefix}.{name}", f"must be >= 0, got {value}")
        for name in ("platform_length", "landing_length", "depth", "lateral_width"):
            value = getattr(self, name)
            require(value > 0, f"{prefix}.{name}", f"must be > 0, got {value}")
        require(self.friction >= 0, f"{prefix}.friction", f"must be >= 0, got {self.friction}")
        require(self.start_x < self.run_up, f"{prefix}.start_x",
                 f"must be < {prefix}.run_up ({self.start_x} >= {self.run_up})")
        require(self.gap_width_min <= self.gap_width_max, f"{prefix}.gap_width_min",
                 f"must be <= {prefix}.gap_width_max ({self.gap_width_min} > {self.gap_width_max})")
        require(isinstance(self.seed, int) and not isinstance(self.seed, bool), f"{prefix}.seed",
                 f"must be an integer, got {self.seed!r}")
        for i, w in enumerate(self.widths):
            require(_finite(w), f"{prefix}.widths[{i}]", f"must be a finite number, got {w!r}")
            require(w > 0, f"{prefix}.widths[{i}]", f"must be > 0, got {w}")
        if self.platform_lengths:
            require(len(self.platform_lengths) == len(self.widths) - 1,
                    f"{prefix}.platform_lengths", f"needs one length between each two of "
                    f"{prefix}.widths ({max(len(self.widths) - 1, 0)}), got "
                    f"{len(self.platform_lengths)}")
        for i, length in enumerate(self.platform_lengths):
            require(_finite(length) and length > 0, f"{prefix}.platform_lengths[{i}]",
                    f"must be a number > 0, got {length!r}")
        if self.kind != "flat":
            require(isinstance(self.num_gaps, int) and not isinstance(self.num_gaps, bool),
                     f"{prefix}.num_gaps", f"must be an integer, got {self.num_gaps!r}")
            require(self.num_gaps >= 1 or len(self.widths) > 0, f"{prefix}.num_gaps",
                     f"must be >= 1 for kind {self.kind!r} (got {self.num_gaps}) unless "
                     f"{prefix}.widths is given")
            require(self.widths or self.gap_width_max > 0, f"{prefix}.gap_width_max",
                     f"must be > 0 for kind {self.kind!r}, got {self.gap_width_max}")
            require(isinstance(self.num_series, int) and self.num_series >= 1,
                     f"{prefix}.num_series", f"must be an integer >= 1, got {self.num_series!r}")
        if self.kind == "stepping_stones":
            require(self.platform_length < self.lateral_width, f"{prefix}.platform_length",
                     f"stones (side {self.platform_length}) must fit in {prefix}.lateral_width "
                     f"({self.lateral_width})")

    def gaps_per_series(self) -> int:
        return len(self.widths) if self.widths else self.num_gaps


class Box(NamedTuple):
    """An axis-aligned terrain box, as registered in the plant (welded to the world)."""

    center: tuple[float, float, float]
    size: tuple[float, float, float]

    @property
    def lo(self) -> np.ndarray:
        return np.asarray(self.center) - 0.5 * np.asarray(self.size)

    @property
    def hi(self) -> np.ndarray:
        return np.asarray(self.center) + 0.5 * np.asarray(self.size)


class TerrainMap:
    """The terrain geometry built from a `TerrainConfig` (see the module docstring).

    Attributes:
        config: the (validated) configuration.
        seed: the seed the widths were drawn with.
        kind: config.kind.
        widths: (G,) gap widths in travel order (all series).
        gaps: list of (x_start, x_end), in travel order.
        gap_starts, gap_ends: (G,) arrays of the same.
        platforms: list of `Box` (empty for flat: the ground is a half-space).
        floor_z: height of the floor half-space (0 for flat, -depth otherwise).
        surface_top: 0, the platforms' top.
        x_min, x_max: x extent of the platforms (-inf, inf for flat).
    """

    surface_top = SURFACE_TOP

    def __init__(self, config: TerrainConfig, seed: Optional[int] = None):
        config.validate()
        self.config = config
        self.seed = config.seed if seed is None else int(seed)
        self.kind = config.kind
        c = config
        if c.kind == "flat":
            self.widths = np.zeros(0)
            self.floor_z = SURFACE_TOP
            self.x_min, self.x_max = -math.inf, math.inf
            segments = []  # platform x intervals
            self.gap_starts = np.zeros(0)
            self.gap_ends = np.zeros(0)
        else:
            n = c.gaps_per_series()
            if c.widths:
                widths = np.tile(np.asarray(c.widths, dtype=float), c.num_series)
            else:
                rng = np.random.default_rng(self.seed)
                widths = rng.uniform(c.gap_width_min, c.gap_width_max, size=n * c.num_series)
            self.widths = widths
            self.floor_z = SURFACE_TOP - c.depth
            starts, ends = [], []
            segments = []  # (x0, x1, is_row_between_gaps)
            x = c.start_x
            x_next = c.run_up
            segments.append((x, x_next, False))
            x = x_next
            for s in range(c.num_series):
                for k in range(n):
                    w = widths[s * n + k]
                    starts.append(x)
                    ends.append(x + w)
                    x = x + w
                    if k < n - 1:
                        strip = c.platform_lengths[k] if c.platform_lengths \
                            else c.platform_length
                        segments.append((x, x + strip, True))
                        x = x + strip
                length = c.series_spacing if s < c.num_series - 1 else c.landing_length
                segments.append((x, x + length, False))
                x = x + length
            self.gap_starts = np.asarray(starts, dtype=float)
            self.gap_ends = np.asarray(ends, dtype=float)
            self.x_min, self.x_max = c.start_x, x
        self.gaps = [(float(a), float(b)) for a, b in zip(self.gap_starts, self.gap_ends)]
        self.platforms = self._make_boxes(segments)
        # Box bounds as (P, 3) arrays for the vectorised queries.
        if self.platforms:
            self.box_lo = np.stack([b.lo for b in self.platforms])
            self.box_hi = np.stack([b.hi for b in self.platforms])
        else:
            self.box_lo = np.zeros((0, 3))
            self.box_hi = np.zeros((0, 3))
        # Exact x/y bounds (without the centre/size round trip) for height_at; Python lists too, for
        # the single-point queries the sensors make every policy step.
        xy_bounds = np.asarray(self._bounds, dtype=float).reshape(-1, 4)
        self._xy_lo, self._xy_hi = xy_bounds[:, [0, 2]], xy_bounds[:, [1, 3]]
        self._box_x_lo = [b[0] for b in self._bounds]
        self._box_x_hi = [b[1] for b in self._bounds]
        self._gap_starts_list = self.gap_starts.tolist()
        self._gap_ends_list = self.gap_ends.tolist()
        # The x index of the point queries relies on the travel-order layout: platforms sorted by
        # x_lo, and a box's x interval never reaching past a later one's.
        assert all(a[0] <= b[0] and a[1] <= b[1] for a, b in zip(self._bounds, self._bounds[1:]))

    @classmethod
    def build(cls, config: TerrainConfig, seed: Optional[int] = None) -> "TerrainMap":
        """The terrain of `config`, widths drawn with `seed` (config.seed when None)."""
        return cls(config, seed)

    def with_seed(self, seed: int) -> "TerrainMap":
        """The same configuration with gap widths redrawn from `seed` (e.g. at an env reset)."""
        return TerrainMap(self.config, seed)

    def _make_boxes(self, segments) -> list[Box]:
        c = self.config
        boxes: list[Box] = []
        self._bounds: list[tuple[float, float, float, float]] = []
        half_w = 0.5 * c.lateral_width
        zc = SURFACE_TOP - 0.5 * c.depth

        def add(x0, x1, y0, y1):
            x0, x1, y0, y1 = float(x0), float(x1), float(y0), float(y1)
            boxes.append(Box((0.5 * (x0 + x1), 0.5 * (y0 + y1), zc),
                             (x1 - x0, y1 - y0, float(c.depth))))
            self._bounds.append((x0, x1, y0, y1))

        for x0, x1, is_row in segments:
            if is_row and c.kind == "stepping_stones":
                side, pitch = c.platform_length, c.platform_length + c.stone_gap_y
                # Stones centred at y = +-(pitch/2 + k pitch), all fully inside lateral_width.
                k = 0
                while 0.5 * pitch + k * pitch + 0.5 * side <= half_w + 1e-12:
                    yc = 0.5 * pitch + k * pitch
                    for sgn in (1.0, -1.0):
                        add(x0, x1, sgn * yc - 0.5 * side, sgn * yc + 0.5 * side)
                    k += 1
            else:
                add(x0, x1, -half_w, half_w)
        return boxes

    # ----------------------------------------------------------------------------------- queries

    def height_at(self, x, y):
        """Terrain height at (x, y): 0 on a platform, floor_z elsewhere; arrays broadcast."""
        if isinstance(x, float) and isinstance(y, float):
            return self.height_at_point(x, y)
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        if x.shape != y.shape:
            x, y = np.broadcast_arrays(x, y)
        if self.kind == "flat":
            h = np.zeros(x.shape)
        else:
            p = np.stack([x, y], axis=-1)[..., None, :]  # against every platform's (P, 2) bounds
            on = ((p >= self._xy_lo) & (p <= self._xy_hi)).all(axis=-1).any(axis=-1)
            h = np.where(on, SURFACE_TOP, self.floor_z)
        return h if h.ndim else float(h)

    def height_at_point(self, x: float, y: float) -> float:
        """`height_at` for one point, on Python floats (no array overhead)."""
        if self.kind == "flat":
            return SURFACE_TOP
        for _, _, y0, y1 in self._boxes_spanning(x, x):
            if y0 <= y <= y1:
                return SURFACE_TOP
        return self.floor_z

    def _boxes_spanning(self, x_min: float, x_max: float) -> list:
        """The platform bounds (x0, x1, y0, y1) whose x interval meets [x_min, x_max]: those with
        x1 >= x_min up to those with x0 <= x_max (both sorted, see the constructor)."""
        return self._bounds[bisect.bisect_left(self._box_x_hi, x_min):
                            bisect.bisect_right(self._box_x_lo, x_max)]

    def ray_distance(self, origin, direction, max_range: float) -> float:
        """Distance along a ray (origin, unit direction: float triples, world) to the first solid,
        at most max_range; 0 from inside solid.  Python floats (the LiDAR casts 15 of these per
        policy step).

        The terrain is a height field: every platform spans [floor_z, 0] in z over its rectangle,
        and the floor fills z <= floor_z.  So a ray from above first meets z = 0, where it hits a
        platform top or enters a gap; in a gap it ends on the floor, through the top, or on the
        first platform side wall its xy path enters.
        """
        ox, oy, oz = origin
        dx, dy, dz = direction
        top, floor = SURFACE_TOP, self.floor_z
        if oz <= floor:
            return 0.0
        if self.kind == "flat":
            return min((top - oz) / dz, max_range) if dz < 0.0 else max_range  # the ground
        if oz > top:
            if dz >= 0.0:
                return max_range
            t0 = (top - oz) / dz
            if t0 >= max_range or self.height_at_point(ox + t0 * dx, oy + t0 * dy) == top:
                return min(t0, max_range)
        elif self.height_at_point(ox, oy) == top:
            return 0.0  # inside a platform
        else:
            t0 = 0.0  # already in a gap
        # In the gap from t0 until the floor (a hit) or the top (beyond it nothing can be hit).
        if dz < 0.0:
            t_end = min((floor - oz) / dz, max_range)
            best = t_end
        else:
            t_end = min((top - oz) / dz, max_range) if dz > 0.0 else max_range
            best = max_range
        x_a, x_b = ox + t0 * dx, ox + t_end * dx
        for x0, x1, y0, y1 in self._boxes_spanning(min(x_a, x_b), max(x_a, x_b)):
            t_in, t_out = t0, t_end  # the part of [t0, t_end] inside this rectangle
            for o, d, lo, hi in ((ox, dx, x0, x1), (oy, dy, y0, y1)):
                if d == 0.0:
                    if not lo <= o <= hi:
                        t_in, t_out = 1.0, 0.0
                        break
                    continue
                a, b = (lo - o) / d, (hi - o) / d
                t_in, t_out = max(t_in, min(a, b)), min(t_out, max(a, b))
            if t_in <= t_out and t_in < best:
                best = t_in
        return best

    def gap_index(self, x):
        """Index of the gap containing x (open interval), -1 if none; vectorised (a float x
        bisects Python lists, as `next_gap`: the env asks once per control step)."""
        if isinstance(x, (float, int)):
            i = bisect.bisect_right(self._gap_ends_list, x)  # first gap with end > x
            return i if i < len(self._gap_ends_list) and x > self._gap_starts_list[i] else -1
        x = np.asarray(x, dtype=float)
        idx = np.searchsorted(self.gap_ends, x, side="right")  # first gap with end > x
        valid = idx < len(self.gap_ends)
        safe = np.minimum(idx, max(len(self.gap_ends) - 1, 0))
        inside = valid & (x > self.gap_starts[safe] if len(self.gap_starts) else False)
        out = np.where(inside, idx, -1)
        return out if out.ndim else int(out)

    def next_gap_edges(self, x):
        """Vectorised next gap: (x_start, x_end, valid) arrays of x's shape.

        The next gap of x is the first gap whose far edge is ahead of x (x_end > x), so a point
        inside a gap gets that gap.  Where there is none, valid is False and the edges are +inf.
        """
        x = np.asarray(x, dtype=float)
        n = len(self.gap_ends)
        idx = np.searchsorted(self.gap_ends, x, side="right")
        valid = idx < n
        if n == 0:
            inf = np.full(x.shape, np.inf)
            return inf, inf.copy(), valid
        safe = np.minimum(idx, n - 1)
        start = np.where(valid, self.gap_starts[safe], np.inf)
        end = np.where(valid, self.gap_ends[safe], np.inf)
        return start, end, valid

    def next_gap(self, x: float) -> Optional[tuple[float, float]]:
        """(x_start, x_end) of the first gap whose far edge is ahead of x, or None.

        One point on Python floats (a bisection), as `next_gap_edges` is for arrays."""
        i = bisect.bisect_right(self._gap_ends_list, float(x))  # first gap with end > x
        if i == len(self._gap_ends_list):
            return None
        return self._gap_starts_list[i], self._gap_ends_list[i]
