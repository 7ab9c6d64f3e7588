"""rapidadapt: rapid behavior adaptation from teleoperation demonstrations.

The C++ core (``rapidadapt._core``) holds all logic; this package re-exports it and adds the
experiments, plots and command line.
"""
from . import _core
from ._core import *  # noqa: F401,F403  (the public C++ API, 1:1)

from .loop import scenario as scenario  # noqa: E402  (adds ControlLoop.run; `as`: re-exported for type checkers)
from .dataframe import to_dataframe as to_dataframe  # noqa: E402  (pandas, imported when called)

__version__: str = _core.__version__
