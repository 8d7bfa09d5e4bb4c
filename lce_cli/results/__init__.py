"""Results of a run: ``results.h5`` written step by step, ``results.xdmf``, ``summary.json``.

Import the submodules (``lce_cli.results.writer`` ...) or the names below; h5py and meshio are
imported only when a file is written or read.
"""

from lce_cli.results.reader import Results, read_results
from lce_cli.results.summary import read_summary, write_summary
from lce_cli.results.writer import ResultsWriter
from lce_cli.results.xdmf import export_vtu, write_xdmf

__all__ = [
    "Results",
    "ResultsWriter",
    "export_vtu",
    "read_results",
    "read_summary",
    "write_summary",
    "write_xdmf",
]
