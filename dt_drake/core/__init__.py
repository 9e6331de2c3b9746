"""The math layer, below Drake: the A1's constants and URDF (`a1`, `a1_urdf`), its kinematics,
the CPG and the gait library (`cpg`, `gaits`), the LIPM/DCM (`lipm`), terrain geometry and gap
features (`terrain`, `gap_features`), the robot-state layout, the rates and the physics-step rule
(`rates`), the typed configs of scenarios, hardware and soaks, the run-folder layout and atomic
writes.  Plain Python and numpy: usable on hardware logs without building a Diagram."""
