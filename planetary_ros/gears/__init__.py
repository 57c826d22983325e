"""Physics of the two-stage planetary gear model (no ROS): config, kinematics, mesh phasing
and tuning law, mesh stiffness, model assembly, integrator, modal analysis, virtual sensors."""
