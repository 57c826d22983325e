"""What a person reads of an analysed run: figures (PNG) and a self-contained HTML report."""

from planetary_ros.exports import lazy_exports

__all__, __getattr__, __dir__ = lazy_exports(
    __name__,
    {
        "ReportError": "errors",
        "figures": "plots",
        "write_figures": "plots",
        "compare_figure": "plots",
        "spectra_figure": "plots",
        "harmonics_figure": "plots",
        "time_figure": "plots",
        "run_up_figures": "run_up",
        "write_run_up": "run_up",
        "sweep_figures": "sweep_plots",
        "write_sweep_figures": "sweep_plots",
        "write_report": "html_report",
        "Row": "harmonic_table",
        "text_lines": "harmonic_table",
        "layout_json": "foxglove_layout",
    },
)
