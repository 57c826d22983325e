"""Physics of the two-stage planetary gear model (no ROS): config, kinematics, mesh phasing
and tuning law, mesh stiffness, model assembly, integrator, modal analysis, virtual sensors."""

from planetary_ros.exports import lazy_exports

__all__, __getattr__, __dir__ = lazy_exports(
    __name__,
    {
        "GearConfig": "config",
        "load_config": "config",
        "from_dict": "config",
        "BUNDLED": "config",
        "ModelError": "errors",
        "Kinematics": "kinematics",
        "LawEntry": "phasing",
        "law": "phasing",
        "predicted": "phasing",
        "stage_phasing": "phasing",
        "tuning_summary": "summary",
        "Mode": "modes",
        "natural_modes": "modes",
        "Profile": "profile",
        "constant": "profile",
        "ramp": "profile",
        "steps": "profile",
        "load_profile": "profile",
        "SensorConfig": "sensors",
        "INTEGRATORS": "sensors",
        "Imperfections": "imperfections",
        "RunSettings": "presets",
        "perfect": "presets",
        "measured_like": "presets",
        "accuracy_grade": "presets",
        "Simulator": "simulator",
        "SimBlock": "simulator",
    },
)
