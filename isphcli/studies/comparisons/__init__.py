"""What is specific to one benchmark in a report, one module per benchmark: ``sdd`` (Table 1 of the paper),
``settling`` (a disc settling in creeping flow, against the exact Stokes speed), ``shear`` (SDR and SDM),
``ddd`` (two discs: drafting, kissing, tumbling; also the ``dkt_uhlmann`` reference, the comparison with
Uhlmann 2005), ``sed`` (single ellipse descent); chosen by a study's ``reference`` key.
``studies/report.py`` is the generic part."""

from .ddd import ddd_columns, ddd_figures, dkt_uhlmann_columns, dkt_uhlmann_figures
from .sed import sed_columns, sed_figures
from .settling import creeping_settling_columns, creeping_settling_figure
from .shear import sdm_columns, sdm_figure, sdr_columns, sdr_figure

COLUMNS = {"sdr": sdr_columns, "sdm": sdm_columns, "ddd": ddd_columns, "sed": sed_columns,
           "dkt_uhlmann": dkt_uhlmann_columns, "creeping_settling": creeping_settling_columns}
# figures beside the generic time series: reference -> fn(data, rows, plt) -> [(fig, file name), ...], with
# data the report's input (its cases' series) and rows its table
FIGURES = {"sdr": sdr_figure, "sdm": sdm_figure, "ddd": ddd_figures, "sed": sed_figures,
           "dkt_uhlmann": dkt_uhlmann_figures, "creeping_settling": creeping_settling_figure}

__all__ = ["COLUMNS", "FIGURES"]
