"""iterdig: learning control in autonomous excavation (Maeda & Rye, IROS 2012).

The simulated hydraulic mini-excavator arm, its inverse model F, the disturbance
datasets and the replay benchmark (Fig. 8, Table I) from Python, with numpy arrays.
Units are SI (m, rad, s); valve commands are normalised to [-1, 1]. Every long call
releases the GIL. See docs/python.md.

Errors: ``ValueError`` for bad input (the message names the file, line, key, value
and range, as the CLI's), :class:`SimulationError` for a failed simulation,
``OSError`` for I/O.
"""

from ._controller import Controller
from ._iterdig import (
    Dataset,
    Machine,
    PassRecord,
    PassResult,
    ReplayResult,
    ReplaySession,
    SimulationError,
    builtin_settings,
    convergence,
    replay,
    table1,
)
from ._sweep import sweep

__all__ = [
    "Controller",
    "Dataset",
    "Machine",
    "PassRecord",
    "PassResult",
    "ReplayResult",
    "ReplaySession",
    "SimulationError",
    "builtin_settings",
    "convergence",
    "replay",
    "sweep",
    "table1",
]
__version__ = "0.1.0"
