"""Builders: the parts every Diagram is made of, added to a DiagramBuilder -- the A1 plant
(`plant`), the controller (`controller`: drive or policy -> CPG -> pattern formation / IK) and the
senses (`sensing`: contact, DCM, gap features, state estimation).  The simulation Diagram
(`dt_drake.diagram`), the hardware bridge (`dt_drake.hardware`) and the simulated robot
(`dt_drake.sim_robot`) are assembled from them."""
