"""Property tests: from any pose inside an arena, ranges match an independent ray cast."""
import math

import numpy as np
from hypothesis import given, settings, strategies as st

import rapidadapt as ra
from test_world import analytic_ranges

_WORLDS = {name: ra.World(name) for name in ("static_obstacle", "t_junction", "corridor")}


@settings(max_examples=60, deadline=None)
@given(name=st.sampled_from(sorted(_WORLDS)), u=st.floats(0.05, 0.95), v=st.floats(0.05, 0.95),
       theta=st.floats(-math.pi, math.pi))
def test_ranges_match_independent_ray_cast(name, u, v, theta):
    w = _WORLDS[name]
    x0, y0, x1, y1 = w.arena.bounds
    w.place(x0 + u * (x1 - x0), y0 + v * (y1 - y0), theta)
    np.testing.assert_allclose(w.ranges(), analytic_ranges(w), atol=1e-3)


@settings(max_examples=30, deadline=None)
@given(thresholds=st.lists(st.floats(0.01, 10.0), min_size=1, max_size=4, unique=True),
       r=st.floats(0.0, 6.0))
def test_discretizer_state_counts_thresholds_below(thresholds, r):
    t = sorted(thresholds)
    d = ra.Discretizer(t)
    assert d.state(0, r) == sum(r >= x for x in t)
