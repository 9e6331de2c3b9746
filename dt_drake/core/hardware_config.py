"""The scenario's robot sections: `hardware:` (the LCM bridge, `HardwareConfig`) and `sim_robot:`
(the simulated A1 behind the same LCM interface, `SimRobotConfig`), and `HardwareScenario`, the
`Scenario` schema with both, so that one YAML serves simulate, sim-robot and bridge.

Plain typed dataclasses (pydrake's `yaml_load_typed`), below every system: the SafetyLayer's and
the StateEstimator's defaults are these (one source), the bridge (`dt_drake.diagrams.hardware`) and the
simulated robot (`dt_drake.diagrams.sim_robot`) read them.
(No `from __future__ import annotations` here: pydrake's yaml_load_typed needs real types.)
"""


import dataclasses as dc
import re

import numpy as np

from dt_drake.core import a1
from dt_drake.core.config import require, require_finite
from dt_drake.lcm.unitree import CHANNEL_LOW_CMD, CHANNEL_LOW_STATE, DAMPING_KD
from dt_drake.core.scenario import Scenario, load_scenario

COMMAND_RATES = (500.0, 1000.0)
LCM_SCHEMES = ("udpm", "memq", "tcpq")
DEFAULT_ROBOT_URL = "udpm://239.255.76.67:7667?ttl=0"  # LCM's default; lcm_server uses it
# StateEstimator kinds: "complementary" (leg kinematics + accelerometer) or "kinematic" (legs only).
ESTIMATORS = ("complementary", "kinematic")


_UDPM = re.compile(r"^udpm://(\d{1,3})\.(\d{1,3})\.(\d{1,3})\.(\d{1,3}):(\d{1,5})(\?[\w=&.]*)?$")


def check_lcm_url(url: str, key: str = "--lcm-url") -> str:
    """Raise ConfigError unless `url` is a usable LCM URL (udpm with a multicast address and a
    port, memq, or tcpq).  DrakeLcm itself only prints an error for a bad URL and continues."""
    require(isinstance(url, str) and "://" in url, key,
            f"expected an LCM URL such as memq:// or {DEFAULT_ROBOT_URL}, got {url!r}")
    scheme = url.split("://", 1)[0]
    require(scheme in LCM_SCHEMES, key, f"unsupported LCM provider {scheme!r} in {url!r}; "
            f"expected one of {', '.join(s + '://' for s in LCM_SCHEMES)}")
    if scheme == "udpm":
        m = _UDPM.match(url)
        require(m is not None, key, f"expected udpm://A.B.C.D:PORT[?ttl=N], got {url!r}")
        octets = [int(g) for g in m.groups()[:4]]
        require(all(o <= 255 for o in octets) and 224 <= octets[0] <= 239, key,
                f"{url!r}: not a multicast address (224.0.0.0 .. 239.255.255.255)")
        require(0 < int(m.group(5)) < 65536, key, f"{url!r}: port out of range")
    return url



def require_joint_q(q, key: str) -> None:
    """ConfigError unless `q` is 12 finite joint angles (A1 order) within the joint limits."""
    require(len(q) == 12, key, f"needs 12 values (A1 joint order), got {len(q)}")
    require_finite(list(q), key)
    q = np.asarray(q, dtype=float)
    require(bool(((q >= a1.Q_MIN) & (q <= a1.Q_MAX)).all()), key, "outside the A1 joint limits")


@dc.dataclass
class SimRobotConfig:
    """The simulated robot's settings (the scenario's `sim_robot:` section)."""

    # LowState publish rate, Hz (lcm_server's loop is 500 Hz; the motors always run at 1 kHz).
    state_rate: float = 1000.0
    # No LowCmd for this long -> damping (the robot side's behaviour), s.
    command_timeout: float = 0.020
    # Damping of a lost command stream and of motor mode 0x00, N m s/rad.
    damping_kd: float = DAMPING_KD
    torque_limit: float = a1.EFFORT_LIMIT
    # Extra one-way delays (rounded to whole plant steps / state periods), s.
    command_latency: float = 0.0
    state_latency: float = 0.0
    # Fraction of messages dropped in each direction (deterministic given `seed`).
    command_drop_rate: float = 0.0
    state_drop_rate: float = 0.0
    seed: int = 0
    # False: the robot publishes no LowState (a dead link; see SimRobot.set_state_stream).
    publish_state: bool = True
    # Initial joints (12, A1 order); empty: the CPG's first stance as in simulation.
    initial_joint_q: list[float] = dc.field(default_factory=list)
    # Initial base height, m; 0: the feet 2 mm above the ground.
    initial_base_height: float = 0.0
    # Sensor errors of the LowState (none by default): white noise per sample (std) and a constant
    # bias, in the IMU's body frame; encoder noise on the joint angles.  Deterministic given `seed`.
    gyro_noise_std: float = 0.0  # rad/s
    gyro_bias: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])  # rad/s
    accel_noise_std: float = 0.0  # m/s^2
    accel_bias: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])  # m/s^2
    encoder_noise_std: float = 0.0  # rad

    def validate(self, prefix: str = "sim_robot") -> None:
        for name in ("state_rate", "command_timeout", "damping_kd", "torque_limit"):
            v = getattr(self, name)
            require_finite(v, f"{prefix}.{name}")
            require(v > 0, f"{prefix}.{name}", f"must be > 0, got {v}")
        require(self.state_rate <= 1000.0, f"{prefix}.state_rate", "must be <= 1000 Hz")
        for name in ("command_latency", "state_latency", "initial_base_height", "gyro_noise_std",
                     "accel_noise_std", "encoder_noise_std"):
            v = getattr(self, name)
            require_finite(v, f"{prefix}.{name}")
            require(v >= 0, f"{prefix}.{name}", f"must be >= 0, got {v}")
        for name in ("command_drop_rate", "state_drop_rate"):
            v = getattr(self, name)
            require_finite(v, f"{prefix}.{name}")
            require(0 <= v < 1, f"{prefix}.{name}", f"must be in [0, 1), got {v}")
        for name in ("gyro_bias", "accel_bias"):
            v = list(getattr(self, name))
            require(len(v) == 3, f"{prefix}.{name}", f"needs 3 values (x, y, z), got {len(v)}")
            require_finite(v, f"{prefix}.{name}")
        if self.initial_joint_q:
            require_joint_q(self.initial_joint_q, f"{prefix}.initial_joint_q")


@dc.dataclass
class HardwareConfig:
    """The bridge's settings (the scenario's `hardware:` section)."""

    # LCM URL; empty means it must come from `--lcm-url`.  The A1's lcm_server uses LCM's default
    # udpm://239.255.76.67:7667?ttl=0 on the PC wired to the robot.
    lcm_url: str = ""
    # LowCmd rate, Hz: 500 (the SDK examples' and lcm_server's 2 ms loop) or 1000 (A1's maximum).
    command_rate: float = 500.0
    # Expected LowState period, s (tick steps over 1.5 x this count as gaps / drops).
    state_period: float = 0.002
    # The watchdog's budget (s): the robot applies damping within this of the last LowState it
    # sent that reached the bridge, latched until a reset.  The bridge trips earlier, at
    # `watchdog_trip_age`, by what the loop adds to the age it can see (see there).
    watchdog_timeout: float = 0.020
    # The damping command's share of that budget: its way over the link and the robot side
    # picking it up and applying it (the simulated A1: up to a 1 ms plant step each), s.
    watchdog_link_allowance: float = 0.002
    # |roll| or |pitch| of the IMU attitude beyond these -> damping (rad).
    roll_limit: float = 0.6
    pitch_limit: float = 0.6
    # Soft start: smoothstep from the measured joints to a crouch (a1.CROUCH_Q, over the fold),
    # then to the stance, both with the soft gains; then the gains blend to the scenario's pd
    # gains over the ramp, and the CPG starts.  Straight from a sagged robot to the stance tips
    # it: a damping lets the legs fold with the feet 7-14 cm ahead of the hips, and the ramp
    # pushes the body back over the hind feet (docs/reliability.md).  The soft gains
    # must hold the A1 up on their own: at Kp 20 the simulated A1 sinks into its hind legs and
    # tips nose-up past the 0.6 rad pitch limit within 1 s, standing or from a crouch, at any Kd
    # of 0.5-2; Kp 40 holds it within 0.09 rad and Kp 60 (this default) within 0.08 rad
    # (tests/hardware/test_hardware_safety.py).
    soft_start_duration: float = 2.0
    soft_start_gain_ramp: float = 0.5
    soft_kp: float = 60.0
    soft_kd: float = 1.5
    soft_start_fold_duration: float = 1.0  # s; 0: no fold, straight to the stance
    soft_start_fold_q: list[float] = dc.field(default_factory=lambda: a1.CROUCH_Q.tolist())
    # Damping mode: servo mode, Kp = 0, Kd = damping_kd (N m s/rad), dq target 0.
    damping_kd: float = DAMPING_KD
    # Worst-case motor torque |tau| + Kp |q_cmd - q| + Kd |dq_cmd - dq| for the measured state is
    # kept under torque_limit * power_level / 10 (power_level 1..10, the SDK's PowerProtect).
    torque_limit: float = a1.EFFORT_LIMIT
    power_level: int = 10
    kp_max: float = 200.0
    kd_max: float = 10.0
    # Largest change of a joint target per command tick, rad (the SDK's PositionProtect).
    jump_limit: float = 0.087
    # Foot forces in newtons = max(footForce - foot_force_offset, 0) * foot_force_scale; the A1's
    # sensors read raw counts (calibrate on your robot), the simulated robot sends newtons.
    foot_force_scale: float = 1.0
    foot_force_offset: float = 0.0
    # Foot contact when that force exceeds this, N.
    contact_force_threshold: float = 20.0
    # Refuse a LowState without the simulated robot's CRC-32 seal (dt_drake.lcm.checks): for
    # `dt-drake sim-robot` (as `dt-drake soak` runs it), never for a real A1, whose crc field
    # holds Unitree's own CRC.  Impossible values (dt_drake.lcm.checks.range_error) are always
    # refused.
    check_state_crc: bool = False
    # "complementary" (leg kinematics + accelerometer) or "kinematic" (legs only).
    estimator: str = "complementary"
    velocity_time_constant: float = 0.05
    # Odometry x axis along the robot's heading at start-up (the IMU yaw is arbitrary).
    zero_initial_yaw: bool = True
    # DriveGate: phase pull to a four-feet-down stance while not running, 1/s.
    hold_gain: float = 10.0
    safety_channel: str = "DT_SAFETY_CMD"
    status_channel: str = "DT_BRIDGE_STATUS"
    action_channel: str = "DT_POLICY_ACTION"
    status_rate: float = 50.0
    action_rate: float = 100.0
    # A real-time run whose simulated time falls this far behind the wall clock e-stops itself.
    max_realtime_lag: float = 0.05

    @property
    def command_period(self) -> float:
        return 1.0 / self.command_rate

    @property
    def watchdog_trip_age(self) -> float:
        """The state age (s, the bridge's LowStateDecoder's) at which the bridge damps, so that the
        robot applies damping within `watchdog_timeout` of the last LowState: the budget less two
        command periods (a LowState waits up to one period for the bridge's next LCM poll, and
        the decoder dates it at its update one period after that, so its age starts up to two
        periods late) and less `watchdog_link_allowance` for the damping command's way to the
        motors."""
        return self.watchdog_timeout - 2 * self.command_period - self.watchdog_link_allowance

    @property
    def pace_lag_threshold(self) -> float:
        """How far behind its real-time pace (simulated s) the bridge keeps a record of running
        (`pace_lags` in its summary): two command periods, the slack the watchdog's trip age
        leaves for the loop."""
        return 2 * self.command_period

    def effective_torque_limit(self) -> float:
        return self.torque_limit * self.power_level / 10.0

    def validate(self, prefix: str = "hardware") -> None:
        if self.lcm_url:
            check_lcm_url(self.lcm_url, f"{prefix}.lcm_url")
        require(self.command_rate in COMMAND_RATES, f"{prefix}.command_rate",
                f"expected one of {COMMAND_RATES} Hz, got {self.command_rate}")
        positive = ("state_period", "watchdog_timeout", "roll_limit", "pitch_limit", "soft_kp",
                    "foot_force_scale",
                    "damping_kd", "torque_limit", "kp_max", "kd_max", "jump_limit",
                    "velocity_time_constant", "status_rate", "action_rate", "max_realtime_lag")
        for name in positive:
            v = getattr(self, name)
            require_finite(v, f"{prefix}.{name}")
            require(v > 0, f"{prefix}.{name}", f"must be > 0, got {v}")
        require_joint_q(self.soft_start_fold_q, f"{prefix}.soft_start_fold_q")
        for name in ("soft_start_duration", "soft_start_gain_ramp", "soft_start_fold_duration",
                     "soft_kd", "hold_gain",
                     "contact_force_threshold", "foot_force_offset"):
            v = getattr(self, name)
            require_finite(v, f"{prefix}.{name}")
            require(v >= 0, f"{prefix}.{name}", f"must be >= 0, got {v}")
        require(self.soft_start_duration > 0, f"{prefix}.soft_start_duration",
                f"must be > 0 s, got {self.soft_start_duration}")
        require(self.torque_limit <= a1.EFFORT_LIMIT, f"{prefix}.torque_limit",
                f"must be <= the A1's {a1.EFFORT_LIMIT} N m, got {self.torque_limit}")
        require(1 <= self.power_level <= 10, f"{prefix}.power_level",
                f"must be 1..10 (10 % .. 100 %), got {self.power_level}")
        require_finite(self.watchdog_link_allowance, f"{prefix}.watchdog_link_allowance")
        require(self.watchdog_link_allowance >= 0, f"{prefix}.watchdog_link_allowance",
                f"must be >= 0, got {self.watchdog_link_allowance}")
        # A healthy link must not trip it: a few lost LowStates in a row are not a dead link.
        least = 2 * self.command_period + self.watchdog_link_allowance + 4 * self.state_period
        require(self.watchdog_timeout >= least - 1e-12, f"{prefix}.watchdog_timeout",
                f"must leave the bridge at least 4 state periods of state age after two command "
                f"periods and the link allowance ({least * 1e3:g} ms), got "
                f"{self.watchdog_timeout * 1e3:g} ms")
        require(self.jump_limit <= 0.5, f"{prefix}.jump_limit",
                f"must be <= 0.5 rad, got {self.jump_limit}")
        require(self.soft_kp <= self.kp_max and self.soft_kd <= self.kd_max, f"{prefix}.soft_kp",
                "soft gains must be within kp_max / kd_max")
        require(self.estimator in ESTIMATORS, f"{prefix}.estimator",
                f"expected one of {ESTIMATORS}, got {self.estimator!r}")
        for name in ("safety_channel", "status_channel", "action_channel"):
            v = getattr(self, name)
            require(bool(v) and v not in (CHANNEL_LOW_CMD, CHANNEL_LOW_STATE), f"{prefix}.{name}",
                    f"must be a non-empty channel other than the robot's, got {v!r}")


@dc.dataclass
class HardwareScenario(Scenario):
    """A `Scenario` with the bridge's `hardware:` and the simulated robot's `sim_robot:` sections.
    """

    hardware: HardwareConfig = dc.field(default_factory=HardwareConfig)
    sim_robot: SimRobotConfig = dc.field(default_factory=SimRobotConfig)

    def validate(self) -> None:
        super().validate()
        self.hardware.validate("hardware")
        self.sim_robot.validate("sim_robot")
        require(self.pd.kp <= self.hardware.kp_max and self.pd.kd <= self.hardware.kd_max, "pd",
                f"gains ({self.pd.kp}, {self.pd.kd}) exceed hardware.kp_max / kd_max "
                f"({self.hardware.kp_max}, {self.hardware.kd_max})")


def load_hardware_scenario(path=None, overrides=()) -> HardwareScenario:
    """`load_scenario` with the `HardwareScenario` schema (ConfigError names a bad key)."""
    return load_scenario(path, overrides, HardwareScenario)
