"""LCM side of dt_drake: the Unitree A1 wire format and the project's own message types.

- :mod:`dt_drake.lcm.unitree`: packed codecs of the SDK v3.3 ``LowCmd`` (730 B) / ``LowState``
  (891 B) structs carried on ``LCM_Low_Cmd`` / ``LCM_Low_State``, strict and guarded
  (never-raising, counted) decoders usable as Drake ``LcmSubscriberSystem`` types.
- :mod:`dt_drake.lcm.monitor`: ``ChannelMonitor``, per-payload accounting of one channel.
- :mod:`dt_drake.lcm.dt_lcm`: lcm-gen bindings of ``safety_cmd_t``, ``bridge_status_t`` and
  ``policy_action_t`` (sources ``dt_drake/lcm/*.lcm``; regenerate with
  ``python -m dt_drake.lcm.regen``).

Importing this package needs only numpy (not pydrake, not lcm).
"""

from .unitree import (  # noqa: F401
    CHANNEL_LOW_CMD,
    CHANNEL_LOW_STATE,
    LOW_LEVEL,
    MODE_DAMPING,
    MODE_SERVO,
    POS_STOP_F,
    VEL_STOP_F,
    GuardedLowCmd,
    GuardedLowState,
    LowCmd,
    LowState,
    PayloadError,
    guarded,
    rejections,
    reset_rejections,
)
