"""dt_drake: the DeepTransition CPG + supraspinal-drive quadruped study as a Drake Diagram."""

import logging

__version__ = "0.1.0"


class _NoDeformableHalfSpaceWarning(logging.Filter):
    """Drake warns at every context creation that half-spaces take no part in deformable
    contact; this project has no deformable bodies, so the line is only noise."""

    def filter(self, record: logging.LogRecord) -> bool:
        return not record.getMessage().startswith("Rigid (non-deformable) half spaces")


logging.getLogger("drake").addFilter(_NoDeformableHalfSpaceWarning())
