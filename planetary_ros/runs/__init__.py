"""Work on runs: simulate a run to a bag, analyse a bag (one window or all of it), compare
two runs, import measured data. Each is a library call that a CLI command fronts; they
read and write bags through :mod:`planetary_ros.bag`, messages through
:mod:`planetary_ros.msgs`, and judge with :mod:`planetary_ros.dsp`.
"""

from planetary_ros.exports import lazy_exports

__all__, __getattr__, __dir__ = lazy_exports(
    __name__,
    {
        "RunError": "errors",
        "RunRequest": "request",
        "SimulationResult": "simulate",
        "simulate_to_bag": "simulate",
        "write_run": "simulate",
        "BagAnalysis": "analyse",
        "analyse_bag": "analyse",
        "RunAnalysis": "analyse_all",
        "analyse_whole_bag": "analyse_all",
        "CampbellData": "campbell",
        "Comparison": "compare",
        "compare_bags": "compare",
        "Identification": "identify",
        "identify_bag": "identify",
        "ImportMap": "import_map",
        "load_map": "import_map",
        "ImportResult": "daq_import",
        "import_file": "daq_import",
        "SweepSettings": "sweep_settings",
        "SweepPoint": "sweep",
        "SweepResult": "sweep",
        "sweep_points": "sweep",
        "run_sweep": "sweep",
    },
)
