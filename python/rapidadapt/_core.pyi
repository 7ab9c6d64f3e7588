# Type information for rapidadapt._core (the pybind11 module). tests/python/test_stubs.py checks
# that every public name of the module is declared here.
from typing import Any, Sequence, overload
import numpy as np
import numpy.typing as npt

__version__: str

# --- core (confidence, keeping rules, stores, learners, measures) ---

# --- network (BeliefNetwork) ---

# --- world (World, sensors, arenas, teachers, rendering) ---
