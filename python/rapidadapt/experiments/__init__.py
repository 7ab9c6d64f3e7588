"""The thesis' experiments in the Box2D world: runs and their measures (runs), the reproduce
targets with their plots and report (reproduce), parameter sweeps (sweep)."""
from .runs import RunResult, SwitchMeasure, load_spec, measure, run_spec, with_overrides  # noqa: F401
