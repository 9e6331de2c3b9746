import math

import numpy as np
import pytest

from dt_drake.core import gap_features as gf
from dt_drake.core.terrain import TerrainConfig, TerrainMap

# Hardware scenario: gaps (3.0, 3.30), (3.44, 3.65), (3.79, 3.97), (4.11, 4.25); depth 0.5.
TM = TerrainMap(TerrainConfig(widths=[0.30, 0.21, 0.18, 0.14]))
IDENTITY = np.eye(3)


def rot_y(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


# ----------------------------------------------------------------------------- distances


def test_feet_gap_distances_hand_placed():
    feet = np.array([[2.5, -0.13, 0.02],   # before gap 0
                     [3.1, 0.13, 0.02],    # inside gap 0
                     [3.35, -0.13, 0.02],  # on the platform between gaps 0 and 1
                     [5.0, 0.13, 0.02]])   # past the last gap
    d = gf.feet_gap_distances(feet, TM)
    assert d.shape == (4, 2)
    np.testing.assert_allclose(d[0], [3.0 - 2.5, 3.3 - 2.5], atol=1e-12)
    np.testing.assert_allclose(d[1], [3.0 - 3.1, 3.3 - 3.1], atol=1e-12)
    np.testing.assert_allclose(d[2], [3.44 - 3.35, 3.65 - 3.35], atol=1e-12)
    np.testing.assert_array_equal(d[3], [1.0, 1.0])  # no gap ahead: clip max
    # (4, 2) input works the same.
    np.testing.assert_array_equal(gf.feet_gap_distances(feet[:, :2], TM), d)


def test_distances_are_clipped():
    feet = np.array([[1.0, 0, 0], [2.3, 0, 0], [2.8, 0, 0], [9.0, 0, 0]])
    d = gf.feet_gap_distances(feet, TM)
    np.testing.assert_allclose(d, [[1.0, 1.0], [0.7, 1.0], [0.2, 0.5], [1.0, 1.0]], atol=1e-12)
    d = gf.feet_gap_distances(feet, TM, clip=(-0.5, 3.0))
    np.testing.assert_allclose(d, [[2.0, 2.3], [0.7, 1.0], [0.2, 0.5], [3.0, 3.0]], atol=1e-12)


def test_front_feet_and_base():
    feet = np.array([[2.9, -0.13, 0], [2.95, 0.13, 0], [2.5, -0.13, 0], [2.55, 0.13, 0]])
    front = gf.front_feet_gap_distances(feet, TM)
    np.testing.assert_allclose(front, [[0.1, 0.4], [0.05, 0.35]], atol=1e-12)
    np.testing.assert_array_equal(gf.front_feet_gap_distances(feet[:2], TM), front)
    np.testing.assert_allclose(gf.base_gap_distances([2.72, 0.0, 0.3], TM), [0.28, 0.58],
                               atol=1e-12)
    np.testing.assert_allclose(gf.base_gap_distances([3.5, 0.0], TM), [-0.06, 0.15], atol=1e-12)


def test_flat_terrain_reads_far_away():
    flat = TerrainMap(TerrainConfig(kind="flat"))
    np.testing.assert_array_equal(gf.feet_gap_distances(np.zeros((4, 3)), flat), np.ones((4, 2)))
    assert not gf.feet_in_gap(np.full((4, 3), -0.2), flat).any()


def test_feet_in_gap():
    r = 0.02  # a1.FOOT_RADIUS
    feet = np.array([
        [3.15, -0.13, -0.03],          # in gap 0, bottom at -0.05: in
        [3.15, 0.13, r],               # over the gap, bottom at platform level: not in
        [2.5, -0.13, 0.0],             # on the run-up, bottom at -0.02 (penetrating): not in
        [3.15, 0.13, r - 0.006],       # over the gap, bottom at -0.006 < -0.005: in
    ])
    np.testing.assert_array_equal(gf.feet_in_gap(feet, TM), [True, False, False, True])
    feet[3, 2] = r - 0.004  # bottom at -0.004: not yet
    np.testing.assert_array_equal(gf.feet_in_gap(feet, TM), [True, False, False, False])
    assert gf.feet_in_gap(feet, TM).dtype == bool
    # Off the side of the platforms counts as a gap too (the terrain height there is the floor).
    assert gf.feet_in_gap(np.array([[0.0, 1.2, -0.1]] * 4), TM).all()


# ---------------------------------------------------------------------------------- lidar


def test_lidar_directions_and_size():
    cfg = gf.LidarConfig()
    assert cfg.num_rays == 15
    d = cfg.directions_base()
    assert d.shape == (15, 3)
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1.0)
    # Channel-major: index = channel * 5 + ray; ray 2 is straight ahead.
    p = math.radians(30.0)
    np.testing.assert_allclose(d[7], [math.cos(p), 0.0, -math.sin(p)], atol=1e-15)


def test_lidar_over_platform_hand_ranges():
    ranges = gf.lidar([0.0, 0.0, 0.3], IDENTITY, TM)
    assert ranges.shape == (15,)
    for ch, pitch in enumerate((15.0, 30.0, 45.0)):
        # Mount at base height: every ray of the channel hits z = 0 at 0.3 / sin(pitch).
        np.testing.assert_allclose(ranges[5 * ch:5 * ch + 5], 0.3 / math.sin(math.radians(pitch)),
                                   rtol=1e-12)


def test_lidar_ray_over_gap_hits_far_wall():
    p = math.radians(30.0)
    # The 30 deg straight-ahead ray (index 7) crosses z = 0 at x = 3.1, inside gap (3.0, 3.3) ...
    base_x = 3.1 - 0.15 - 0.6 * math.cos(p)
    ranges = gf.lidar([base_x, 0.0, 0.3], IDENTITY, TM)
    # ... and continues down to the far wall x = 3.3, reached 0.2 / cos(30) later at
    # z = -0.2 tan(30) = -0.115 (above the floor at -0.5).
    assert ranges[7] == pytest.approx(0.6 + 0.2 / math.cos(p), rel=1e-12)


def test_lidar_ray_over_wide_gap_hits_floor():
    wide = TerrainMap(TerrainConfig(widths=[1.0]))  # gap (3.0, 4.0)
    cfg = gf.LidarConfig(pitch_deg=[45.0, 90.0], yaw_deg=[0.0])
    # Origin x = 3.05: the 45 deg ray reaches the floor z = -0.5 at x = 3.85, still in the gap.
    ranges = gf.lidar([2.9, 0.0, 0.3], IDENTITY, wide, cfg)
    np.testing.assert_allclose(ranges, [0.8 * math.sqrt(2.0), 0.8], rtol=1e-12)


def test_lidar_near_wall_and_max_range():
    # A ray pointing back (yaw 180 deg) and down from below the platform level inside a gap hits
    # the near wall x = 3.0 of gap 0.
    cfg = gf.LidarConfig(mount_xyz=[0.0, 0.0, 0.0], pitch_deg=[0.0], yaw_deg=[180.0],
                         max_range=2.0)
    ranges = gf.lidar([3.2, 0.0, -0.1], IDENTITY, TM, cfg)
    assert ranges[0] == pytest.approx(0.2, rel=1e-12)
    # Horizontal ray above the platforms: nothing within range.
    cfg = gf.LidarConfig(pitch_deg=[0.0], yaw_deg=[0.0], max_range=2.0)
    assert gf.lidar([0.0, 0.0, 0.3], IDENTITY, TM, cfg)[0] == 2.0
    # A ray starting inside solid reads 0.
    assert gf.lidar([0.0, 0.0, -0.1], IDENTITY, TM, cfg)[0] == 0.0


def test_lidar_follows_base_pitch():
    # Base pitched 30 deg nose-down: the horizontal channel looks 30 deg down, and the mount point
    # (0.15, 0, 0) moves to z = 0.3 - 0.15 sin(30) = 0.225.
    cfg = gf.LidarConfig(pitch_deg=[0.0], yaw_deg=[0.0])
    r = gf.lidar([0.0, 0.0, 0.3], rot_y(math.radians(30.0)), TM, cfg)
    assert r[0] == pytest.approx(0.225 / 0.5, rel=1e-12)


def test_lidar_on_flat():
    flat = TerrainMap(TerrainConfig(kind="flat"))
    r = gf.lidar([10.0, 5.0, 0.3], IDENTITY, flat)
    np.testing.assert_allclose(r[5:10], 0.6, rtol=1e-12)


# ---------------------------------------------------------------------------- height scan


def test_height_scan_grid():
    cfg = gf.HeightScanConfig()
    pts = cfg.points_base()
    assert cfg.num_points == 60 and pts.shape == (60, 2)
    np.testing.assert_allclose(pts[0], [0.13, -0.23])
    np.testing.assert_allclose(pts[4], [0.13, 0.23])
    np.testing.assert_allclose(pts[5], [0.13 + 0.54 / 11, -0.23])
    np.testing.assert_allclose(pts[-1], [0.67, 0.23])


def test_height_scan_over_gap_exact_cells():
    # Base at x = 2.8: grid rows at x = 2.8 + 0.13 + k 0.54/11 = 2.930, 2.979, 3.028, 3.077,
    # 3.126, 3.175, 3.225, 3.274 | 3.323, 3.372, 3.421 | 3.470: rows 2-7 fall in gap (3.0, 3.3),
    # rows 8-10 on the platform (3.3, 3.44), row 11 in gap (3.44, 3.65).
    gap_rows = {2, 3, 4, 5, 6, 7, 11}
    expected_abs = np.array([[-0.5 if k in gap_rows else 0.0] * 5 for k in range(12)]).ravel()
    h = gf.height_scan([2.8, 0.0, 0.3], 0.0, TM)
    np.testing.assert_allclose(h, expected_abs - 0.3, atol=1e-15)
    cfg = gf.HeightScanConfig(relative_to_base=False)
    np.testing.assert_array_equal(gf.height_scan([2.8, 0.0, 0.3], 0.0, TM, cfg), expected_abs)


def test_height_scan_rotates_with_yaw():
    # Yaw 90 deg: the scan's y axis points along world -x, so columns iy = 0..4 sample world
    # x = 3.15 + 0.23, + 0.115, 0, -0.115, -0.23 = 3.38 (platform), 3.265, 3.15, 3.035 (gap 0),
    # 2.92 (run-up), on every row.
    cfg = gf.HeightScanConfig(relative_to_base=False)
    h = gf.height_scan([3.15, -0.4, 0.3], math.pi / 2, TM, cfg).reshape(12, 5)
    np.testing.assert_array_equal(h, np.tile([0.0, -0.5, -0.5, -0.5, 0.0], (12, 1)))


# -------------------------------------------------------------------------------- config


def test_config_yaml_and_validation():
    from pydrake.common.yaml import yaml_load_typed

    cfg = yaml_load_typed(schema=gf.GapFeaturesConfig, data=(
        "distance_clip: [-0.5, 2.0]\nlidar:\n  pitch_deg: [20, 40, 60]\n  yaw_deg: [0]\n"
        "height_scan:\n  nx: 6\n"))
    cfg.validate()
    assert cfg.distance_clip == [-0.5, 2.0] and cfg.lidar.num_rays == 3
    assert cfg.height_scan.num_points == 30 and cfg.lidar.max_range == 2.0
    with pytest.raises(ValueError, match=r"gap_features\.distance_clip"):
        gf.GapFeaturesConfig(distance_clip=[1.0, -1.0]).validate()
    with pytest.raises(ValueError, match=r"gap_features\.lidar\.max_range"):
        gf.GapFeaturesConfig(lidar=gf.LidarConfig(max_range=0.0)).validate()
    with pytest.raises(ValueError, match=r"gap_features\.height_scan\.x_min"):
        gf.GapFeaturesConfig(height_scan=gf.HeightScanConfig(x_min=1.0, x_max=0.0)).validate()


def test_float_and_vectorised_distances_agree():
    tm = TerrainMap.build(TerrainConfig(kind="gaps", seed=5))
    x = np.random.default_rng(1).uniform(-1.0, tm.x_max + 1.0, size=400)
    x[:4] = tm.gap_starts[0], tm.gap_ends[0], tm.gap_ends[-1], tm.gap_starts[1] - 1e-9  # edges
    vectorised = gf.gap_edge_distances(x, tm)
    one_by_one = np.array([gf.edge_distances(float(v), tm) for v in x])
    np.testing.assert_array_equal(one_by_one, vectorised)
    assert gf.gap_edge_distances(x[0], tm).shape == (2,)
