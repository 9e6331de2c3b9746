"""Build the open-loop trot Diagram from Python, simulate it, and read a logged port.

    python diagrams/open_loop.py [SCENARIO.yaml] [--seconds S]
"""

import argparse
from pathlib import Path

from pydrake.systems.analysis import Simulator

from dt_drake.core import robot_state
from dt_drake.diagrams.locomotion import build_locomotion_diagram
from dt_drake.core.scenario import load_scenario

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("scenario", nargs="?", default=Path(__file__).with_name("flat_trot.yaml"))
parser.add_argument("--seconds", type=float, default=3.0)
args = parser.parse_args()

scenario = load_scenario(args.scenario, [f"duration={args.seconds}"])
built = build_locomotion_diagram(scenario, log_period=0.01, log_ports=["robot_state", "cpg_state"])
print("exported outputs:", [built.diagram.get_output_port(i).get_name()
                            for i in range(built.diagram.num_output_ports())])

simulator = Simulator(built.diagram)
simulator.AdvanceTo(scenario.duration)

# Every exported port can be logged; here the base trajectory and the oscillator phases.
context = simulator.get_context()
state_log = built.extra["loggers"]["robot_state"].FindLog(context)
base = state_log.data()[robot_state.POS]
cpg_log = built.extra["loggers"]["cpg_state"].FindLog(context).data()
print(f"t = {state_log.sample_times()[-1]:.2f} s: base moved {base[0, -1] - base[0, 0]:.3f} m "
      f"forward, height {base[2].min():.3f}..{base[2].max():.3f} m, "
      f"final amplitudes r = {cpg_log[0:4, -1].round(3)}")
