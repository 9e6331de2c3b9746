"""Domain randomisation reaches the simulation (context-level changes, undone at the next reset)."""

import gymnasium as gym
import numpy as np
import pytest

from dt_drake.core import a1


def make(**settings):
    return gym.make("dt_drake/FlatTerrain-v0", episode__duration=0.2, **settings).unwrapped


def total_mass(env):
    return env.locomotion.plant.CalcTotalMass(env._sim.plant_context)


def test_everything_off_by_default():
    env = make()
    _, info = env.reset(seed=0)
    assert info["randomisation"] == {} and info["action_latency_steps"] == 0
    assert total_mass(env) == pytest.approx(a1.TOTAL_MASS, rel=1e-6)


def test_mass_and_com():
    env = make(randomisation__added_base_mass=[1.5, 1.5],
               randomisation__base_com_offset=[0.02, 0, 0])
    _, info = env.reset(seed=0)
    assert total_mass(env) == pytest.approx(a1.TOTAL_MASS + 1.5, rel=1e-6)
    com = env._sim.trunk.CalcCenterOfMassInBodyFrame(env._sim.plant_context)
    assert com[0] == pytest.approx(a1.TRUNK_COM[0] + info["randomisation"]["base_com_offset"][0])


def test_friction_and_gains():
    from pydrake.geometry import Role

    env = make(randomisation__friction=[0.3, 0.3], randomisation__pd_gain_scale=[0.5, 0.5])
    env.reset(seed=0)
    sg = env.locomotion.scene_graph
    inspector = sg.get_query_output_port().Eval(sg.GetMyContextFromRoot(env.context)).inspector()
    for gid in inspector.GetAllGeometryIds(Role.kProximity):
        f = inspector.GetProximityProperties(gid).GetProperty("material", "coulomb_friction")
        assert f.static_friction() == pytest.approx(0.3)
    plant = env.locomotion.plant
    gains = plant.get_joint_actuator(plant.GetJointActuatorIndices()[0]).get_controller_gains()
    assert (gains.p == pytest.approx(0.5 * a1.KP_DEFAULT)
            and gains.d == pytest.approx(0.5 * a1.KD_DEFAULT))


def test_latency_delays_the_drive():
    env = make(randomisation__action_latency_steps=[2, 2])
    env.reset(seed=0)
    mus = [env.step(np.ones(8))[4]["mu"][0] for _ in range(3)]
    assert mus == [2.25, 2.25, 4.0]  # two steps of the reset action (mid-range), then a


def test_push_and_noise():
    env = make(randomisation__push_force=[50.0, 50.0], randomisation__push_interval=[0.01, 0.01],
               randomisation__observation_noise={"joint_vel": 1.0})
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.zeros(8))
    assert "push_force" not in info  # the first push comes push_interval (0.01 s) after the start
    _, _, _, _, info = env.step(np.zeros(8))
    assert np.linalg.norm(info["push_force"]) == pytest.approx(50.0)
    quiet = make()
    obs_quiet, _ = quiet.reset(seed=0)
    obs_noisy, _ = env.reset(seed=0)
    js = env.observation_slices["joint_vel"]
    assert not np.allclose(obs_noisy[js], obs_quiet[js])
    other = np.ones(len(obs_quiet), bool)
    other[js] = False
    np.testing.assert_array_equal(obs_noisy[other], obs_quiet[other])


def test_unknown_noise_group():
    from dt_drake.core.config import ConfigError

    with pytest.raises(ConfigError, match="observation_noise.lidar"):
        make(randomisation__observation_noise={"lidar": 0.1})


def test_dcm_estimator_follows_the_randomised_trunk():
    """3 kg added and a 5 cm CoM offset: the estimator's com is the plant's own CoM (it was
    13 mm off when the estimator modelled the default trunk), and the default is restored."""
    env = make(randomisation__added_base_mass=[3.0, 3.0],
               randomisation__base_com_offset=[0.05, 0.05, 0.05])
    for seed in (0, 1):
        env.reset(seed=seed)
        for _ in range(20):
            env.step(np.zeros(env.action_space.shape))
        sim = env._sim
        plant = sim.locomotion.plant
        com = sim.locomotion.port("com").Eval(env.context)
        np.testing.assert_allclose(com[:3], plant.CalcCenterOfMassPositionInWorld(
            sim.plant_context), atol=1e-12)
        np.testing.assert_allclose(com[3:], plant.CalcCenterOfMassTranslationalVelocityInWorld(
            sim.plant_context), atol=1e-12)
    plain = make()
    plain.reset(seed=0)
    sim = plain._sim
    np.testing.assert_allclose(sim.locomotion.port("com").Eval(plain.context)[:3],
                               sim.locomotion.plant.CalcCenterOfMassPositionInWorld(
                                   sim.plant_context), atol=1e-12)
