"""Builders: the parts every Diagram is made of, added to a DiagramBuilder -- the A1 plant
(`plant`), the controller (`controller`: drive or policy -> CPG -> pattern formation / IK) and the
senses (`sensing`: contact, DCM, gap features, state estimation).  The simulation Diagram
(`dt_drake.diagrams.locomotion`), the hardware bridge (`dt_drake.diagrams.hardware`) and the simulated robot
(`dt_drake.diagrams.sim_robot`) are assembled from them."""
