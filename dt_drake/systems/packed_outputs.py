"""PackedOutputs: a sensor as one packed Python computation plus C++ slices of it."""

from __future__ import annotations

from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import Selector, SelectorParams


class PackedOutputs(Diagram):
    """Base of the sensor systems: `calc` (a LeafSystem) computes all of a sensor's readings into
    one packed output per pull, in one Python callback, and a C++ Selector serves the named
    slices of it as output ports.

    A Python callback from the simulator costs tens of microseconds at the 100 Hz policy rate
    (measured in docs/performance.md), so one per output port would cost more than the readings
    themselves.  Inputs of `calc` are exported under their names; each output port is either a
    slice of the packed port or one of `calc`'s other outputs, exported in `port_order`.
    """

    def __init__(self, calc: LeafSystem, packed_port: str, slices: dict[str, slice],
                 port_order: list[str]):
        super().__init__()
        builder = DiagramBuilder()
        builder.AddNamedSystem("calc", calc)
        for i in range(calc.num_input_ports()):
            port = calc.get_input_port(i)
            builder.ExportInput(port, port.get_name())
        packed = calc.GetOutputPort(packed_port)
        params = SelectorParams()
        params.inputs = [SelectorParams.InputPortParams(name=packed_port, size=packed.size())]
        params.outputs = [
            SelectorParams.OutputPortParams(name=name, selections=[
                SelectorParams.OutputSelection(input_port_index=0, input_offset=i)
                for i in range(part.start, part.stop)])
            for name, part in slices.items()]
        selector = builder.AddNamedSystem("slices", Selector(params))
        builder.Connect(packed, selector.get_input_port(0))
        for name in port_order:
            source = selector if name in slices else calc
            builder.ExportOutput(source.GetOutputPort(name), name)
        builder.BuildInto(self)
        self.calc = calc
