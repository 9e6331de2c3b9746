"""`dt-drake soak`: the simulated A1 and the bridge as two processes over LCM UDP multicast, a
fault injector on the link between them, and what comes out of it, measured.

    sim-robot ──LCM_Low_State──> :7667 ──> injector, faults ──> :7668 ──> bridge
              <──LCM_Low_Cmd────       <──                  <──       <──

The command first re-runs itself in a network namespace of its own (`unshare -n`, then
`ip link set lo up` and a 239.0.0.0/8 route on lo), where only loopback exists, so no datagram
can reach a real interface; it never sends a datagram from the machine's own namespace.  Inside,
the robot and the bridge each get their own LCM port of the same group, and the injector (this
process) forwards between them (`Link`), each direction through a `link_faults.Direction`.

The program (`SoakConfig`): a mild link the robot must trot through; each per-datagram fault
alone (drop, delay + jitter, reordering, duplication, truncated and bit-flipped datagrams, bad
LowState fields); a frozen state, the state stream stopping and resuming, the command stream
stopping and resuming, a burst of stale commands after a pause; all per-datagram faults mixed;
repeated until the duration.  Each segment waits for the bridge to have run cleanly for `settle`
s; a latched damping is reset by the operator (this process, on DT_SAFETY_CMD) `reset_after` s
after the faults cleared, so the bridge soft-starts again.  Timing is the robot's simulated clock
(its LowState ticks); wall-clock delays are divided by the real-time rate.

Measured (`dt_drake.apps.soak_report.analyse`): the robot side's check of every applied command
(CommandMonitor: joint, velocity, feed-forward and applied-torque limits), damping latencies
after each stopped or frozen stream, the first command after each recovery (soft-start gains,
no jump), rejected payloads against the bad ones injected, RSS of both processes, their exit
codes, and the mild segments' progress.  The report: JSON, a one-screen summary and a figure of
the torque the commands ask for beside the torque the motors apply around each fault; beside it
link.npz, the attitude of every LowState the robot sent and the bridge's mode changes.
"""

from __future__ import annotations

import dataclasses as dc
import heapq
import json
import math
import os
import signal
import socket
import struct
import subprocess
import sys
import threading
import time
from array import array
from pathlib import Path

from dt_drake.core import atomic_file
from dt_drake.core.config import ConfigError
from dt_drake.lcm.unitree import CHANNEL_LOW_CMD as LOW_CMD, CHANNEL_LOW_STATE as LOW_STATE
from dt_drake.core.link_faults import Direction
from dt_drake.core.soak_config import EVENT_FAULTS, RATE_FAULTS, STALL, FaultRates, SoakConfig
from dt_drake.apps.soak_report import analyse, figure

# LCM's default group, a port per side; 4 MB socket buffers (the kernel's default of 208 kB holds
# about a hundred datagrams, a few hundred ms of a stalled receiver at these rates).
ROBOT_URL = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
BRIDGE_URL = "udpm://239.255.76.67:7668?ttl=0&recv_buf_size=4194304"
NAMESPACE_ENV = "DT_DRAKE_SOAK_NAMESPACE"  # set by the re-run inside the namespace
_TICK = struct.Struct("<I")
_TICK_AT = 839  # LowState.tick's byte offset
_RPY = struct.Struct("<3f")
_RPY_AT = 50  # LowState.imu.rpy's
STARTUP_TIMEOUT = 180.0  # wall s for a process to come up (or to take a lift)
LIFTED_TILT = 0.1  # rad of roll and pitch below which a lifted robot is back on its feet


# ------------------------------------------------------------------------------------------
# The namespace
# ------------------------------------------------------------------------------------------
def in_own_namespace() -> bool:
    """True when loopback is the only network interface (a fresh network namespace)."""
    return [name for _, name in socket.if_nameindex()] == ["lo"]


def _interrupt(signum, frame):
    raise KeyboardInterrupt


def rerun_in_namespace(argv: list[str]) -> int:
    """Run `dt-drake <argv>` again inside a new network namespace; its exit status (a TERM to
    this process goes on to it)."""
    import shutil

    if shutil.which("unshare") is None or shutil.which("ip") is None:
        raise ConfigError("soak: needs `unshare` and `ip` (util-linux, iproute2) to make a "
                          "network namespace of its own")
    script = ("ip link set lo up && ip route add 239.0.0.0/8 dev lo && exec \"$0\" -m "
              "dt_drake.cli \"$@\"")
    env = {**os.environ, NAMESPACE_ENV: "1"}
    inner = subprocess.Popen(["unshare", "-n", "--", "sh", "-c", script, sys.executable, *argv],
                             env=env)
    signal.signal(signal.SIGTERM, lambda signum, frame: inner.terminate())
    try:
        return inner.wait()
    except KeyboardInterrupt:  # Ctrl-C reached the inner soak too (one process group)
        return inner.wait()


def check_namespace() -> None:
    if not in_own_namespace():
        raise ConfigError("soak: not inside a network namespace of its own (interfaces "
                          f"{[n for _, n in socket.if_nameindex()]}); multicast stays off")


# ------------------------------------------------------------------------------------------
# The program
# ------------------------------------------------------------------------------------------
@dc.dataclass
class Segment:
    fault: str
    duration: float  # simulated s
    rates: FaultRates = dc.field(default_factory=FaultRates)  # both directions
    start: float = math.nan  # robot time, set when it begins
    end: float = math.nan
    last_state: float = math.nan  # robot time of the last LowState forwarded before an outage


def one_alone(rates: FaultRates, name: str) -> FaultRates:
    """`rates` with only the fault `name` (delay: delay and jitter)."""
    keep = ("delay", "jitter") if name == "delay" else (name,)
    return FaultRates(**{k: getattr(rates, k) for k in keep})


def cycle(config: SoakConfig) -> list[Segment]:
    """One round of the program (repeated until the duration)."""
    c = config
    out = [Segment("mild", c.mild_duration, c.mild)]
    out += [Segment(name, c.segment, one_alone(c.alone, name)) for name in RATE_FAULTS]
    out += [Segment(name, c.stale_pause if name == "stale_burst" else c.outage)
            for name in EVENT_FAULTS]
    out.append(Segment("mixed", 2 * c.segment, c.mixed))
    by_name = {s.fault: s for s in out}
    return [by_name[name] for name in c.program]


# ------------------------------------------------------------------------------------------
# The link
# ------------------------------------------------------------------------------------------
class Link:
    """Forwards LowState robot -> bridge and LowCmd bridge -> robot through the faults of the
    current segment; plays the operator (resets) and follows the bridge's status."""

    def __init__(self, config: SoakConfig, hardware):
        import lcm

        self.config, self.rate = config, config.realtime_rate
        self.robot, self.bridge = lcm.LCM(ROBOT_URL), lcm.LCM(BRIDGE_URL)
        self.reset_channel = hardware.safety_channel
        # A reordered datagram waits 1.5 state periods: the next one overtakes it.
        lag = 1.5 * hardware.state_period
        self.states = Direction(config.seed, 1, lag, states=True)
        self.commands = Direction(config.seed, 2, lag, states=False)
        self.lock = threading.Condition()
        self.queue: list = []  # (due wall time, seq, lcm, channel, payload)
        self.seq = 0
        self.segment: Segment | None = None
        self.robot_time = -1.0  # the newest LowState tick received, s
        self.tilt = 0.0  # its largest of |roll|, |pitch|, rad
        # Every LowState the robot sent, as the injector got it: (robot time, roll, pitch, yaw).
        self.attitude = array("d")
        self.last_forwarded = None  # the newest LowState forwarded (bytes)
        self.held: list[bytes] = []  # commands held back for a stale burst
        self.commands_seen = 0
        self.status = None  # the newest bridge_status_t
        self.status_log: list[tuple[float, int, str]] = []  # (robot time, mode, reason) changes
        # (bridge time, robot time) at every status once the robot runs: the two clocks drift
        # apart when one process falls behind, so `robot_time_at` interpolates between them.
        self.clocks = array("d")
        self.delivered = {LOW_STATE: 0, LOW_CMD: 0}
        # Datagrams delivered after one the injector got later, per channel and fault class.
        self.arrivals = {LOW_STATE: 0, LOW_CMD: 0}
        self._last_arrival = {LOW_STATE: 0, LOW_CMD: 0}
        self.out_of_order: dict[str, dict[str, int]] = {LOW_STATE: {}, LOW_CMD: {}}
        self.stalls: list[tuple[float, float, str]] = []  # (robot time, simulated s, what)
        self._last_seen = {LOW_STATE: None, LOW_CMD: None}
        self.stop = threading.Event()
        for lc, channel, handler in ((self.robot, LOW_STATE, self._on_state),
                                     (self.bridge, LOW_CMD, self._on_command),
                                     (self.bridge, hardware.status_channel, self._on_status)):
            lc.subscribe(channel, handler).set_queue_capacity(0)  # 0: no limit (LCM's is 30)
        self.threads = [threading.Thread(target=self._pump, args=(lc,), daemon=True)
                        for lc in (self.robot, self.bridge)]
        self.threads.append(threading.Thread(target=self._deliver, daemon=True))
        for t in self.threads:
            t.start()

    # -- receiving ------------------------------------------------------------------------
    def _pump(self, lc) -> None:
        while not self.stop.is_set():
            lc.handle_timeout(50)

    def _forward(self, direction: Direction, lc, channel: str, payload: bytes) -> None:
        """`payload` through `direction`'s faults onto the delivery queue."""
        now = time.monotonic()
        deliveries = direction.decide(
            payload, now * self.rate if self.config.jitter_keeps_order else None)
        with self.lock:
            self.arrivals[channel] += 1
            for delay, data in deliveries:
                self.seq += 1
                heapq.heappush(self.queue, (now + delay / self.rate, self.seq, lc, channel,
                                            data, self.arrivals[channel]))
            self.lock.notify()

    def _gap(self, channel: str, what: str) -> None:
        now = time.monotonic()
        last, self._last_seen[channel] = self._last_seen[channel], now
        if last is not None and (now - last) * self.rate > STALL:
            self.stalls.append((self.robot_time, (now - last) * self.rate, what))

    def _on_state(self, channel, data) -> None:
        self._gap(LOW_STATE, "robot's LowState stream")
        if len(data) > _TICK_AT + 4:
            self.robot_time = _TICK.unpack_from(data, _TICK_AT)[0] * 1e-6
            roll, pitch, yaw = _RPY.unpack_from(data, _RPY_AT)
            self.tilt = max(abs(roll), abs(pitch))
            self.attitude.extend((self.robot_time, roll, pitch, yaw))
        s = self.segment
        active = s is not None and s.start <= self.robot_time < s.end
        if active and s.fault == "state_stop":
            return
        if active and s.fault == "frozen_state" and self.last_forwarded is not None:
            data = self.last_forwarded  # the same tick again
        else:
            self.last_forwarded = data
        self._forward(self.states, self.bridge, LOW_STATE, data)

    def _on_command(self, channel, data) -> None:
        self._gap(LOW_CMD, "bridge's LowCmd stream")
        self.commands_seen += 1
        s = self.segment
        active = s is not None and s.start <= self.robot_time < s.end
        if active and s.fault == "command_stop":
            return
        if active and s.fault == "stale_burst":
            self.held.append(data)
            return
        if self.held:  # the burst: everything held back, at once, then this one
            held, self.held = self.held, []
            for payload in held:
                self._forward(self.commands, self.robot, LOW_CMD, payload)
        self._forward(self.commands, self.robot, LOW_CMD, data)

    def _on_status(self, channel, data) -> None:
        from dt_drake.lcm.dt_lcm import bridge_status_t

        try:
            msg = bridge_status_t.decode(data)
        except ValueError:
            return
        if self.robot_time >= 0:
            self.clocks.extend((msg.utime * 1e-6, self.robot_time))
        if self.status is None or (msg.mode, msg.reason) != (self.status.mode, self.status.reason):
            self.status_log.append((self.robot_time, int(msg.mode), msg.reason))
        self.status = msg

    def robot_time_at(self, bridge_times):
        """The robot's time when the bridge's clock read each of `bridge_times` (s; within a
        status period and the status's way over the link), None before the robot ran."""
        import numpy as np

        if not self.clocks:
            return None
        bridge, robot = np.frombuffer(self.clocks, float).reshape(-1, 2).T
        return np.interp(bridge_times, bridge, robot)

    # -- sending ----------------------------------------------------------------------------
    def _deliver(self) -> None:
        while not self.stop.is_set():
            with self.lock:
                while not self.queue and not self.stop.is_set():
                    self.lock.wait(0.05)
                if not self.queue:
                    continue
                due = self.queue[0][0]
                wait = due - time.monotonic()
                if wait > 0:
                    self.lock.wait(wait)
                    continue
                late, _, lc, channel, payload, arrival = heapq.heappop(self.queue)
            late = (time.monotonic() - late) * self.rate
            if late > STALL:
                self.stalls.append((self.robot_time, late, "injector's delivery"))
            if arrival < self._last_arrival[channel]:  # overtaken by a later datagram
                s = self.segment
                fault = s.fault if s is not None and s.start <= self.robot_time < s.end \
                    else "clean"
                self.out_of_order[channel][fault] = self.out_of_order[channel].get(fault, 0) + 1
            self._last_arrival[channel] = max(self._last_arrival[channel], arrival)
            lc.publish(channel, payload)
            self.delivered[channel] += 1

    # -- the program ------------------------------------------------------------------------
    def begin(self, segment: Segment) -> None:
        """Start `segment` now (robot time): its rates on both directions."""
        segment.start = self.robot_time
        segment.end = segment.start + segment.duration
        if segment.fault in ("state_stop", "frozen_state"):
            segment.last_state = self.robot_time  # the newest state the bridge may still get
        self.states.rates = segment.rates
        self.commands.rates = dc.replace(segment.rates, bad_field=0.0)
        self.segment = segment

    def end(self) -> None:
        self.states.rates = self.commands.rates = FaultRates()

    def lift_robot(self) -> None:
        from dt_drake.diagrams.sim_robot import LIFT_CHANNEL

        self.robot.publish(LIFT_CHANNEL, b"")

    def reset_bridge(self, reason: str) -> None:
        from dt_drake.lcm.dt_lcm import safety_cmd_t

        m = safety_cmd_t()
        m.utime, m.estop, m.reset, m.reason = int(time.time() * 1e6), False, True, reason
        self.bridge.publish(self.reset_channel, m.encode())

    def close(self) -> None:
        self.stop.set()
        with self.lock:
            self.lock.notify()
        for t in self.threads:
            t.join(timeout=2)


# ------------------------------------------------------------------------------------------
# The processes
# ------------------------------------------------------------------------------------------
class Process:
    """A `dt-drake` subcommand in its own process group; output in OUT/NAME.log, RSS sampled."""

    def __init__(self, name: str, args: list[str], out: Path):
        self.name, self.log = name, out / f"{name}.log"
        with self.log.open("w") as sink:
            self.proc = subprocess.Popen([sys.executable, "-m", "dt_drake.cli", *map(str, args)],
                                         stdout=sink, stderr=subprocess.STDOUT,
                                         start_new_session=True)
        self.rss: list[tuple[float, int]] = []  # (robot time, kB)

    def alive(self) -> bool:
        return self.proc.poll() is None

    def sample_rss(self, robot_time: float) -> None:
        try:
            for line in Path(f"/proc/{self.proc.pid}/status").read_text().splitlines():
                if line.startswith("VmRSS:"):
                    self.rss.append((robot_time, int(line.split()[1])))
        except OSError:
            pass

    def send(self, sig) -> None:
        if self.alive():
            os.killpg(self.proc.pid, sig)

    def wait(self, timeout: float) -> int | None:
        try:
            return self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.send(signal.SIGKILL)
            self.proc.wait()
            return None


def _wait_for(condition, processes, what: str) -> None:
    deadline = time.monotonic() + STARTUP_TIMEOUT
    while not condition():
        for p in processes:
            if not p.alive():
                raise ConfigError(f"soak: {p.name} exited while {what} (see {p.log}):\n"
                                  + p.log.read_text()[-2000:])
        if time.monotonic() > deadline:
            raise ConfigError(f"soak: timed out {what}")
        time.sleep(0.05)


def run(config: SoakConfig, out: Path, print_fn=print) -> dict:
    """The soak, inside its namespace: returns the report (also written to OUT/report.json)."""
    from dt_drake.core.hardware_config import load_hardware_scenario
    from dt_drake.systems.safety_layer import MODE_DAMPING, MODE_RUNNING

    check_namespace()
    out.mkdir(parents=True, exist_ok=True)
    # Ctrl-C handled here, so that the children start with its default action (a soak started in
    # the background inherits SIGINT ignored, and the bridge would ignore the stop below).
    signal.signal(signal.SIGINT, signal.default_int_handler)
    # TERM (a stopped soak) unwinds like Ctrl-C, through the `finally` that stops both processes.
    signal.signal(signal.SIGTERM, _interrupt)
    scenario = load_hardware_scenario(config.scenario, config.scenario_overrides)
    hw = scenario.hardware
    sets = [a for s in [*config.scenario_overrides, "hardware.check_state_crc=true"]
            for a in ("--set", s)]
    rate = ["--realtime-rate", config.realtime_rate, "--quiet"]
    link = Link(config, hw)
    start_wall = time.monotonic()
    # The bridge first (it waits, damping, for a state), then the robot, so the robot stands up
    # under the bridge's soft start instead of sagging while the bridge loads.
    bridge = Process("bridge", ["bridge", config.scenario, "--lcm-url", BRIDGE_URL, "--json",
                                out / "bridge.json", *rate, *sets], out)
    robot = None
    segments: list[Segment] = []
    resets: list[tuple[float, str]] = []
    lifts: list[float] = []
    try:
        _wait_for(lambda: link.commands_seen > 0, [bridge], "waiting for the bridge")
        robot = Process("robot", ["sim-robot", config.scenario, "--lcm-url", ROBOT_URL,
                                  "--duration", config.duration, "--record", out / "robot.npz",
                                  "--json", out / "robot.json", *rate, *sets], out)
        _wait_for(lambda: link.robot_time >= 0, [bridge, robot], "waiting for the robot")
        program, k = cycle(config), 0
        clean_since = last_reset = None
        next_rss = 0.0
        tail = 0.5  # the last simulated seconds run on a clean link
        deadline = time.monotonic() + 1.5 * config.duration / config.realtime_rate + 120
        print_fn(f"soak: robot and bridge up after {time.monotonic() - start_wall:.0f} s; "
                 f"{config.duration:g} s of simulated time at {config.realtime_rate:g} x real "
                 f"time (about {config.duration / config.realtime_rate / 60:.0f} min)")
        while robot.alive() and bridge.alive() and time.monotonic() < deadline:
            t = link.robot_time
            if time.monotonic() >= next_rss:
                next_rss = time.monotonic() + 1.0
                bridge.sample_rss(t)
                robot.sample_rss(t)
            seg = link.segment
            if seg is not None and t < seg.end:
                time.sleep(0.002)
                continue
            if seg is not None:
                link.end()
            status = link.status
            mode = status.mode if status is not None else None
            cleared = seg.end if seg is not None else 0.0
            if mode == MODE_DAMPING:
                clean_since = None
                if t >= cleared + config.reset_after and (last_reset is None or
                                                          t - last_reset > 0.5):
                    if link.tilt > min(hw.roll_limit, hw.pitch_limit):
                        # Fallen: on its feet first (the robot takes it within 50 ms of its
                        # time), then at once the reset, before the damping folds its legs.
                        link.lift_robot()
                        lifts.append(t)
                        _wait_for(lambda: link.tilt < LIFTED_TILT, [robot], "lifting the robot")
                    link.reset_bridge("soak operator")
                    last_reset = t
                    resets.append((t, status.reason))
            elif mode == MODE_RUNNING:
                clean_since = t if clean_since is None else clean_since
            else:
                clean_since = None
            nxt = program[k % len(program)]
            if clean_since is not None and t - clean_since >= config.settle and \
                    t + nxt.duration < config.duration - tail:
                nxt = dc.replace(nxt)
                link.begin(nxt)
                segments.append(nxt)
                k += 1
                clean_since = None
            time.sleep(0.002)
        link.end()
        robot_code = robot.wait(timeout=max(deadline - time.monotonic(), 0) + 60)
        bridge.send(signal.SIGINT)  # the bridge runs until Ctrl-C: it damps and reports
        bridge_code = bridge.wait(timeout=60)
    finally:
        for p in (robot, bridge):
            if p is not None and p.alive():
                p.send(signal.SIGKILL)
        link.close()
    report = analyse(config, scenario, link, segments, resets, bridge, robot,
                     {"bridge": bridge_code, "robot": robot_code}, out)
    report["host"]["robot_lifted"] = len(lifts)
    report["wall_s"] = time.monotonic() - start_wall
    atomic_file.write_text(out / "report.json", json.dumps(report, indent=2, default=float) +
                           "\n")
    figure(out / "robot.npz", segments, out / "torque.png")
    save_link_record(link, out / "link.npz")
    return report


def save_link_record(link: Link, path: Path) -> None:
    """The injector's record beside the robot's: every LowState's attitude as sent (robot
    time, roll, pitch, yaw) and the bridge's mode changes (robot time, mode)."""
    import numpy as np

    with atomic_file.replacing(path, "wb") as f:
        np.savez(f, attitude=np.frombuffer(link.attitude, float).reshape(-1, 4),
                 bridge_mode=np.array([(t, m) for t, m, _ in link.status_log], float))
