"""dt_drake: the DeepTransition CPG + supraspinal-drive quadruped study as a Drake Diagram."""

__version__ = "0.1.0"
