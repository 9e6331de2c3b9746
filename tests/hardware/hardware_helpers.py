"""Helpers for the hardware-bridge tests: the simulated robot and the bridge in ONE Diagram on one
DrakeLcm("memq://") (never udpm: nothing leaves the process)."""

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pydrake")

from pydrake.lcm import DrakeLcm  # noqa: E402
from pydrake.systems.analysis import Simulator  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
HARDWARE_TROT = ROOT / "diagrams" / "hardware_trot.yaml"

# The simulated robot starts standing in the pattern's stance, so the tests shorten the soft start
# and leave out its fold to a crouch (tests/hardware/test_hardware_safety.py runs both).
SHORT_SOFT_START = ["hardware.soft_start_duration=0.2", "hardware.soft_start_gain_ramp=0.1",
                    "hardware.soft_start_fold_duration=0"]
TROT_OMEGA = 15.0  # rad/s, a constant drive for drive="external"


class Loop:
    """A built closed loop with its Simulator; `raw` records (channel, bytes) in delivery order.
    drive None: the scenario's policy when an override sets `policy`, else its open-loop trot."""

    def __init__(self, overrides=(), drive=None, log=None, record=(), policy=None):
        from dt_drake.core.hardware_config import load_hardware_scenario
        from dt_drake.diagrams.sim_robot import build_closed_loop

        self.scenario = load_hardware_scenario(HARDWARE_TROT, list(overrides))
        self.lcm = DrakeLcm("memq://")
        self.raw = []
        for ch in record:
            self.lcm.Subscribe(ch, lambda data, ch=ch: self.raw.append((ch, bytes(data))))
        if log is not None:
            from dt_drake.diagrams.hardware import BridgeLog
            from dt_drake.lcm.unitree import CHANNEL_LOW_STATE

            self.log = BridgeLog(log)
            self.log.record(self.lcm, (CHANNEL_LOW_STATE, self.scenario.hardware.safety_channel))
        else:
            self.log = None
        self.loop = build_closed_loop(self.scenario, self.lcm, drive=drive, log=self.log,
                                      policy=policy)
        self.robot, self.ctrl = self.loop.robot, self.loop.controller
        self.sim = Simulator(self.loop.diagram)
        self.ctx = self.sim.get_mutable_context()
        if drive == "external":
            self.set_drive()
        self.sim.Initialize()

    def set_drive(self, mu=1.0, omega=TROT_OMEGA, x_offset=0.0):
        d = self.loop.diagram
        for name, v in (("mu", mu), ("omega", omega), ("x_offset", x_offset)):
            d.GetInputPort(name).FixValue(self.ctx, np.broadcast_to(np.asarray(v, float), 4).copy())

    def advance(self, t):
        self.sim.AdvanceTo(t)
        return self.status()

    def status(self):
        return self.ctrl.status(self.ctx)

    @property
    def period(self):
        return self.scenario.hardware.command_period

    def close(self):
        if self.log is not None:
            self.log.close()
