import math

import numpy as np
import pytest

from dt_drake.builders.plant import add_terrain_to_plant
from dt_drake.core.terrain import Box, TerrainConfig, TerrainMap

HARDWARE_WIDTHS = [0.30, 0.21, 0.18, 0.14]
# run_up 3.0, platforms 0.14 between gaps: edges by hand.
HARDWARE_GAPS = [(3.0, 3.30), (3.44, 3.65), (3.79, 3.97), (4.11, 4.25)]


def hardware_map(**kw) -> TerrainMap:
    return TerrainMap(TerrainConfig(widths=list(HARDWARE_WIDTHS), **kw))


# ---------------------------------------------------------------------------------- config


def test_defaults_are_the_paper_values():
    c = TerrainConfig()
    c.validate()
    assert c.kind == "gaps"
    assert (c.gap_width_min, c.gap_width_max) == (0.14, 0.20)
    assert c.platform_length == 0.14
    assert c.num_gaps == 4
    assert c.run_up == 3.0 and c.start_x == -1.0
    assert c.widths == []


def test_yaml_load_typed():
    from pydrake.common.yaml import yaml_load_typed

    c = yaml_load_typed(
        schema=TerrainConfig,
        data="kind: gaps\nwidths: [0.30, 0.21, 0.18, 0.14]\ndepth: 0.7\nseed: 3\n",
    )
    assert c.widths == HARDWARE_WIDTHS and c.depth == 0.7 and c.seed == 3
    assert c.platform_length == 0.14  # default kept


@pytest.mark.parametrize(
    "kwargs, key",
    [
        (dict(gap_width_min=0.3, gap_width_max=0.2), "terrain.gap_width_min"),
        (dict(gap_width_min=-0.1), "terrain.gap_width_min"),
        (dict(gap_width_min=-0.3, gap_width_max=-0.1), "terrain.gap_width_min"),
        (dict(widths=[0.2, -0.1]), "terrain.widths[1]"),
        (dict(widths=[0.2, 0.0]), "terrain.widths[1]"),
        (dict(num_gaps=0), "terrain.num_gaps"),
        (dict(kind="stepping_stones", num_gaps=0), "terrain.num_gaps"),
        (dict(kind="lava"), "terrain.kind"),
        (dict(platform_length=0.0), "terrain.platform_length"),
        (dict(depth=-0.5), "terrain.depth"),
        (dict(friction=-1.0), "terrain.friction"),
        (dict(lateral_width=0.0), "terrain.lateral_width"),
        (dict(run_up=-2.0), "terrain.start_x"),
        (dict(num_series=0), "terrain.num_series"),
        (dict(landing_length=math.nan), "terrain.landing_length"),
        (dict(widths=[0.2, 0.3], platform_lengths=[0.1, 0.1]), "terrain.platform_lengths"),
        (dict(platform_lengths=[0.1]), "terrain.platform_lengths"),
        (dict(widths=[0.2, 0.3], platform_lengths=[0.0]), "terrain.platform_lengths[0]"),
    ],
)
def test_bad_config_names_the_key(kwargs, key):
    with pytest.raises(ValueError) as err:
        TerrainConfig(**kwargs).validate()
    assert key in str(err.value)
    with pytest.raises(ValueError):
        TerrainMap(TerrainConfig(**kwargs))


def test_min_max_message_shows_the_values():
    with pytest.raises(ValueError,
                       match=r"terrain\.gap_width_min.*terrain\.gap_width_max \(0\.3 > 0\.2\)"):
        TerrainConfig(gap_width_min=0.3, gap_width_max=0.2).validate()


def test_zero_gaps_is_fine_on_flat_and_with_explicit_widths():
    """num_gaps 0 is refused for gaps unless widths say how many (test above); flat has none, and
    explicit widths give their own count, after the default 3 m run-up."""
    flat = TerrainConfig(kind="flat", num_gaps=0)
    flat.validate()
    assert TerrainMap(flat).gaps == []
    explicit = TerrainConfig(kind="gaps", num_gaps=0, widths=[0.2])
    explicit.validate()
    np.testing.assert_allclose(TerrainMap(explicit).gaps, [(3.0, 3.2)], atol=1e-12)


# --------------------------------------------------------------------------------- geometry


def test_explicit_widths_give_hand_computed_edges():
    tm = hardware_map()
    assert len(tm.gaps) == 4
    for (a, b), (ea, eb) in zip(tm.gaps, HARDWARE_GAPS):
        assert a == pytest.approx(ea, abs=1e-12) and b == pytest.approx(eb, abs=1e-12)
    np.testing.assert_allclose(tm.widths, HARDWARE_WIDTHS, atol=1e-15)
    # Run-up [-1, 3], three 0.14 platforms between gaps, landing [4.25, 9.25].
    expected = [(-1.0, 3.0), (3.30, 3.44), (3.65, 3.79), (3.97, 4.11), (4.25, 9.25)]
    assert len(tm.platforms) == 5
    for box, (x0, x1) in zip(tm.platforms, expected):
        np.testing.assert_allclose(box.lo, [x0, -1.0, -0.5], atol=1e-12)
        np.testing.assert_allclose(box.hi, [x1, 1.0, 0.0], atol=1e-12)
    assert tm.floor_z == -0.5 and tm.surface_top == 0.0
    assert tm.x_min == -1.0 and tm.x_max == pytest.approx(9.25)


def test_explicit_widths_override_num_gaps():
    tm = TerrainMap(TerrainConfig(widths=[0.3, 0.2], num_gaps=7))
    assert len(tm.gaps) == 2


def test_seeded_widths_within_range_and_reproducible():
    c = TerrainConfig(num_gaps=8, seed=11)
    a, b = TerrainMap(c), TerrainMap(c)
    assert len(a.widths) == 8
    assert np.all(a.widths >= 0.14) and np.all(a.widths <= 0.20)
    np.testing.assert_array_equal(a.widths, b.widths)
    assert a.gaps == b.gaps
    np.testing.assert_array_equal(a.widths, np.random.default_rng(11).uniform(0.14, 0.20, 8))
    other = a.with_seed(12)
    assert not np.allclose(other.widths, a.widths)
    np.testing.assert_array_equal(other.widths, TerrainMap.build(c, seed=12).widths)
    np.testing.assert_array_equal(TerrainMap.build(c).widths, a.widths)
    # Consecutive gaps separated by exactly one platform length; first gap at the run-up.
    assert a.gap_starts[0] == 3.0
    np.testing.assert_allclose(a.gap_starts[1:] - a.gap_ends[:-1], 0.14, atol=1e-12)
    np.testing.assert_allclose(a.gap_ends - a.gap_starts, a.widths, atol=1e-12)


def test_two_series():
    tm = TerrainMap(TerrainConfig(widths=[0.2, 0.2], num_series=2, series_spacing=1.0))
    expected = [(3.0, 3.2), (3.34, 3.54), (4.54, 4.74), (4.88, 5.08)]
    for (a, b), (ea, eb) in zip(tm.gaps, expected):
        assert (a, b) == (pytest.approx(ea), pytest.approx(eb))
    assert tm.x_max == pytest.approx(10.08)


def test_platform_lengths_set_each_strip_of_every_series():
    """The official Isaac tile as its collision mesh has it (gap_crossing_official.yaml): strips of
    0.10 m, then 0.15 m beside the 0.40 m gaps, a series every 6 m."""
    tm = TerrainMap(TerrainConfig(widths=[0.3, 0.3, 0.3, 0.4, 0.4, 0.4],
                                  platform_lengths=[0.1, 0.1, 0.1, 0.15, 0.15], run_up=2.787,
                                  num_series=2, series_spacing=3.3, landing_length=3.3))
    first = [(2.787, 3.087), (3.187, 3.487), (3.587, 3.887), (3.987, 4.387), (4.537, 4.937),
             (5.087, 5.487)]
    expected = first + [(a + 6.0, b + 6.0) for a, b in first]
    assert len(tm.gaps) == 12
    for (a, b), (ea, eb) in zip(tm.gaps, expected):
        assert (a, b) == (pytest.approx(ea, abs=1e-12), pytest.approx(eb, abs=1e-12))
    assert tm.x_max == pytest.approx(11.487 + 3.3)
    assert tm.height_at(3.137, 0.0) == 0.0 and tm.height_at(3.3, 0.0) == tm.floor_z


def test_height_at_hand_points():
    tm = hardware_map()
    x = np.array([0.0, 2.99, 3.0, 3.15, 3.30, 3.40, 3.50, 3.70, 3.90, 4.05, 4.2, 5.0, 9.3, -1.5])
    h = tm.height_at(x, np.zeros_like(x))
    expected = [0, 0, 0, -0.5, 0, 0, -0.5, 0, -0.5, 0, -0.5, 0, -0.5, -0.5]
    np.testing.assert_array_equal(h, expected)
    # Outside the lateral width: floor.
    assert tm.height_at(0.0, 1.01) == -0.5 and tm.height_at(0.0, -0.99) == 0.0
    assert isinstance(tm.height_at(3.15, 0.0), float)
    # Broadcasting and shape.
    assert tm.height_at(np.zeros((2, 3)), 0.0).shape == (2, 3)


def test_gap_index_and_next_gap():
    tm = hardware_map()
    x = np.array([0.0, 3.0, 3.1, 3.3, 3.5, 3.8, 4.2, 4.25, 6.0])
    np.testing.assert_array_equal(tm.gap_index(x), [-1, -1, 0, -1, 1, 2, 3, -1, -1])
    assert tm.gap_index(3.1) == 0 and isinstance(tm.gap_index(3.1), int)
    assert tm.next_gap(0.0) == (3.0, pytest.approx(3.3))
    assert tm.next_gap(3.1) == (3.0, pytest.approx(3.3))  # inside: that gap
    assert tm.next_gap(3.35) == (pytest.approx(3.44), pytest.approx(3.65))
    assert tm.next_gap(4.25) is None and tm.next_gap(7.0) is None
    s, e, v = tm.next_gap_edges(np.array([0.0, 3.35, 5.0]))
    np.testing.assert_allclose(s[:2], [3.0, 3.44])
    np.testing.assert_allclose(e[:2], [3.3, 3.65])
    np.testing.assert_array_equal(v, [True, True, False])
    assert np.isinf(s[2]) and np.isinf(e[2])


def test_flat():
    tm = TerrainMap(TerrainConfig(kind="flat"))
    assert tm.gaps == [] and tm.platforms == [] and tm.floor_z == 0.0
    np.testing.assert_array_equal(tm.height_at([0.0, 3.1, 100.0], [0.0, 5.0, 0.0]), 0.0)
    assert tm.next_gap(0.0) is None
    np.testing.assert_array_equal(tm.gap_index([0.0, 3.1]), [-1, -1])


def test_stepping_stones():
    tm = TerrainMap(TerrainConfig(kind="stepping_stones", widths=[0.2, 0.2, 0.2]))
    # Rows of stones between gaps: side 0.14, pitch 0.2, centres +-0.1, +-0.3, ..., +-0.9.
    assert len(tm.platforms) == 2 + 2 * 10
    row_x = 3.2 + 0.07
    assert tm.height_at(row_x, 0.0) == -0.5  # lateral gap on the centre line
    assert tm.height_at(row_x, 0.13) == 0.0 and tm.height_at(row_x, -0.13) == 0.0  # A1 feet
    assert tm.height_at(row_x, 0.2) == -0.5
    assert tm.height_at(3.1, 0.13) == -0.5  # an x-gap
    stones = [b for b in tm.platforms if b.size[1] < 1.0]
    np.testing.assert_allclose(sorted(b.center[1] for b in stones[:10]),
                               [-0.9, -0.7, -0.5, -0.3, -0.1, 0.1, 0.3, 0.5, 0.7, 0.9], atol=1e-12)
    assert all(b.size[0] == pytest.approx(0.14) and b.size[1] == pytest.approx(0.14)
               for b in stones)


# ------------------------------------------------------------------------------------ plant


def _plant_with(tm):
    from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
    from pydrake.systems.framework import DiagramBuilder

    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.001)
    ids = add_terrain_to_plant(plant, tm)
    plant.Finalize()
    return plant, scene_graph, ids


def test_plant_boxes_match_terrain_map():
    from pydrake.geometry import Box as DrakeBox, HalfSpace, Role

    tm = hardware_map(friction=0.7)
    plant, scene_graph, ids = _plant_with(tm)
    inspector = scene_graph.model_inspector()
    world_frame = plant.GetBodyFrameIdOrThrow(plant.world_body().index())
    collision = inspector.GetGeometries(world_frame, Role.kProximity)
    visual = inspector.GetGeometries(world_frame, Role.kIllustration)
    assert len(collision) == len(tm.platforms) + 1 == len(ids["collision"])
    assert len(visual) == len(tm.platforms) + 1
    for gid, box in zip(ids["collision"][:-1], tm.platforms):
        shape = inspector.GetShape(gid)
        assert isinstance(shape, DrakeBox)
        np.testing.assert_allclose([shape.width(), shape.depth(), shape.height()], box.size,
                                   atol=1e-12)
        X = inspector.GetPoseInFrame(gid)
        np.testing.assert_allclose(X.translation(), box.center, atol=1e-12)
        np.testing.assert_allclose(X.rotation().matrix(), np.eye(3), atol=1e-15)
        # Top at z = 0.
        assert X.translation()[2] + 0.5 * shape.height() == pytest.approx(0.0, abs=1e-12)
        mu = inspector.GetProximityProperties(gid).GetProperty("material", "coulomb_friction")
        assert mu.static_friction() == 0.7 and mu.dynamic_friction() == 0.7
    floor = ids["collision"][-1]
    assert isinstance(inspector.GetShape(floor), HalfSpace)
    np.testing.assert_allclose(inspector.GetPoseInFrame(floor).translation(), [0, 0, -0.5])
    # Plant boxes' x extents are the TerrainMap's platforms (hence exactly complement the gaps).
    extents = sorted(
        (inspector.GetPoseInFrame(g).translation()[0] - 0.5 * inspector.GetShape(g).width(),
         inspector.GetPoseInFrame(g).translation()[0] + 0.5 * inspector.GetShape(g).width())
        for g in ids["collision"][:-1])
    for k, (a, b) in enumerate(HARDWARE_GAPS):
        assert extents[k][1] == pytest.approx(a, abs=1e-12)
        assert extents[k + 1][0] == pytest.approx(b, abs=1e-12)


def test_plant_flat_is_one_half_space():
    from pydrake.geometry import HalfSpace

    tm = TerrainMap(TerrainConfig(kind="flat", friction=0.9))
    plant, scene_graph, ids = _plant_with(tm)
    inspector = scene_graph.model_inspector()
    assert ids["names"] == ["ground"] and len(ids["collision"]) == 1
    gid = ids["collision"][0]
    assert isinstance(inspector.GetShape(gid), HalfSpace)
    np.testing.assert_allclose(inspector.GetPoseInFrame(gid).translation(), [0, 0, 0])
    mu = inspector.GetProximityProperties(gid).GetProperty("material", "coulomb_friction")
    assert mu.static_friction() == 0.9


def test_box_helpers():
    b = Box((1.0, 0.0, -0.25), (4.0, 2.0, 0.5))
    np.testing.assert_allclose(b.lo, [-1.0, -1.0, -0.5])
    np.testing.assert_allclose(b.hi, [3.0, 1.0, 0.0])


# ------------------------------------------------- the float point queries against brute force

def _slab_reference(tm, origin, direction, max_range):
    """Brute-force ray cast: slab test against every platform box and the floor as a box."""
    lo = np.vstack([tm.box_lo, [-np.inf, -np.inf, -np.inf]])
    hi = np.vstack([tm.box_hi, [np.inf, np.inf, tm.floor_z]])
    best = max_range
    for a, b in zip(lo, hi):
        t_in, t_out = 0.0, np.inf
        for k in range(3):
            if direction[k] == 0.0:
                if not a[k] <= origin[k] <= b[k]:
                    t_in, t_out = 1.0, 0.0
                continue
            t1, t2 = (a[k] - origin[k]) / direction[k], (b[k] - origin[k]) / direction[k]
            t_in, t_out = max(t_in, min(t1, t2)), min(t_out, max(t1, t2))
        if t_in <= t_out:
            best = min(best, t_in)
    return best


@pytest.mark.parametrize("kind", ["flat", "gaps", "stepping_stones"])
def test_point_queries_match_brute_force(kind):
    tm = TerrainMap.build(TerrainConfig(kind=kind, seed=3))
    rng = np.random.default_rng(7)
    x_hi = 5.0 if kind == "flat" else tm.x_max + 0.5
    for i in range(2000):
        # Origins above, in and below the platforms (the gaps start at x = 3).
        o = rng.uniform([-0.7, -0.7, -0.6], [x_hi, 0.7, 0.6])
        d = rng.normal(size=3)
        if i % 4 == 0:
            d[rng.integers(3)] = 0.0  # axis-parallel rays
        d /= np.linalg.norm(d)
        o, d = o.tolist(), d.tolist()
        assert tm.ray_distance(o, d, 2.0) == pytest.approx(_slab_reference(tm, o, d, 2.0),
                                                           abs=1e-12)
        assert tm.height_at_point(o[0], o[1]) == tm.height_at(np.array([o[0]]), np.array([o[1]]))[0]
        gap = tm.next_gap(o[0])
        start, end, valid = tm.next_gap_edges(np.array([o[0]]))
        assert gap == ((start[0], end[0]) if valid[0] else None)
