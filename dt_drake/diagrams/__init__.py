"""The Diagrams and what runs them: the simulated locomotion Diagram (`locomotion`), its runner
and logs (`simulate`), the hardware bridge over LCM (`hardware`) and the simulated A1 on the
other end of that link (`sim_robot`).  Built from `dt_drake.builders`."""
