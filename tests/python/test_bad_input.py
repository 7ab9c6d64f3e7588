"""Every bad input gives a clear exception that names the value and what is allowed."""
import math

import numpy as np
import pytest

import rapidadapt as ra


@pytest.mark.parametrize("alpha, fragment", [
    ([1.0, float("nan")], r"alpha\[1\] = nan.*finite and > 0"),
    ([1.0, float("inf")], r"alpha\[1\] = inf"),
    ([-1.0, 2.0], r"alpha\[0\] = -1"),
    ([0.0, 2.0], r"alpha\[0\] = 0"),
    ([3.0], r"at least 2"),
])
def test_bad_alpha(alpha, fragment):
    with pytest.raises(ValueError, match=fragment):
        ra.confidence_change(np.array(alpha), 0, 0.5)
    with pytest.raises(ValueError, match=fragment):
        ra.confidence(np.array(alpha), 0.5)


@pytest.mark.parametrize("u", [0.0, -0.1, 0.5000001, 1.0, math.nan])
def test_bad_u(u):
    with pytest.raises(ValueError, match=r"0 < u <= 0.5"):
        ra.confidence([1.0, 2.0], u)
    with pytest.raises(ValueError, match=r"0 < u <= 0.5"):
        ra.SignificanceConfig(u=u)


@pytest.mark.parametrize("theta", [0.0, 1.0, -1e-6, 2.0, math.nan])
def test_bad_theta(theta):
    with pytest.raises(ValueError, match=r"0 < theta < 1"):
        ra.SignificanceConfig(theta=theta)


def test_bad_j_and_behaviors():
    with pytest.raises(ValueError, match=r"j = 2 .*\[0, 2\)"):
        ra.confidence_change([1.0, 2.0], 2, 0.5)
    with pytest.raises(ValueError, match=r"j = -1"):
        ra.confidence_change([1.0, 2.0], -1, 0.5)
    with pytest.raises(ValueError, match=r"\[0, 3\)"):
        ra.EvidenceStore(3).offer(5)
    with pytest.raises(ValueError, match=r"m must be >= 2"):
        ra.PreferenceLearner(1)
    with pytest.raises(ValueError, match=r"\[0, 3\)"):
        ra.PreferenceLearner(3).observe(3)


def test_bad_shapes_and_dtypes():
    with pytest.raises(TypeError, match=r"numeric array.*dtype <U1"):
        ra.confidence(np.array(["a", "b"]), 0.5)
    with pytest.raises(ValueError, match=r"shape \(m,\) or \(N, m\)"):
        ra.confidence(np.ones((2, 2, 2)), 0.5)
    with pytest.raises(ValueError, match=r"shape \(N,\) = \(3,\)"):
        ra.confidence_change(np.ones((3, 2)), np.array([0, 1]), 0.5)
    learner = ra.PolicyLearner(3, [2, 2, 2])
    with pytest.raises(TypeError, match=r"integer array; got dtype float64"):
        learner.posterior(np.array([0.0, 1.0, 1.0]))  # never silently truncated
    with pytest.raises(ValueError, match=r"shape \(3,\).*got \(2,\)"):
        learner.posterior([0, 1])
    with pytest.raises(ValueError, match=r"sensor 2 = 5.*\[0, 2\)"):
        learner.observe([0, 1, 5], 0)
    with pytest.raises(ValueError, match=r"states has 2 columns"):
        learner.posterior_batch(np.zeros((4, 2), int))
    with pytest.raises(ValueError, match=r"shape \(N, 3\)"):
        learner.observe_batch(np.zeros((4, 3), int), np.zeros(5, int))
    with pytest.raises(ValueError, match=r"does not fit a 32-bit integer"):
        learner.posterior(np.array([0, 1, 2**40]))
    with pytest.raises(ValueError, match=r"sensor_states\[1\] = 1"):
        ra.PolicyLearner(3, [2, 1])


@pytest.mark.parametrize("kwargs, fragment", [
    ({"criterion": "bogus"}, r"criterion 'bogus' is unknown: allowed are 'observed', 'decision'"),
    ({"estimator": "map"}, r"estimator 'map' is unknown: allowed are 'mean', 'ml'"),
    ({"forget": "all"}, r"forget 'all' is unknown: allowed are 'switch', 'none'"),
    ({"capacity": -1}, r"capacity must be >= 0"),
])
def test_bad_rule_names_and_values(kwargs, fragment):
    with pytest.raises(ValueError, match=fragment):
        ra.SignificanceConfig(**kwargs)


def test_bad_baselines():
    with pytest.raises(ValueError, match=r"n must be >= 1"):
        ra.Window(0)
    with pytest.raises(ValueError, match=r"0 < decay <= 1"):
        ra.Forgetting(0.0)
    with pytest.raises(ValueError, match=r"estimator 'x' is unknown"):
        ra.KeepAll(estimator="x")
    with pytest.raises(TypeError):
        ra.EvidenceStore(3, "significance")
