"""PolicyLearner.posterior/act read int32 and int64 1-D arrays without the general conversion; every
other input takes the general path. All give the same answers and the same errors."""
import numpy as np
import pytest

import rapidadapt as ra


@pytest.fixture
def learner():
    rng = np.random.default_rng(3)
    l = ra.PolicyLearner(3, [2, 3, 2, 4])
    for _ in range(40):
        l.observe(np.array([rng.integers(2), rng.integers(3), rng.integers(2), rng.integers(4)]), int(rng.integers(3)))
    return l


def forms(states):
    wide = np.array(states, dtype=np.int64)
    strided = np.repeat(wide, 2)[::2]
    assert not strided.flags["C_CONTIGUOUS"]
    return [list(states), tuple(states), wide, wide.astype(np.int32), wide.astype(np.int16), wide.astype(np.uint8),
            wide.astype(">i8"), strided, strided.astype(np.int32)]


def test_every_input_form_answers_alike(learner):
    for states in ([0, 0, 0, 0], [1, 2, 1, 3], [0, 1, 1, 2]):
        expected = learner.posterior(np.array(states, dtype=np.int64))
        assert isinstance(expected, np.ndarray) and expected.shape == (3,) and expected.dtype == np.float64
        for form in forms(states):
            np.testing.assert_array_equal(learner.posterior(form), expected)
            assert learner.act(form) == int(np.argmax(expected))


def test_each_posterior_is_a_fresh_array(learner):
    a = learner.posterior(np.zeros(4, dtype=np.int32))
    b = learner.posterior(np.zeros(4, dtype=np.int32))
    a[:] = -1
    assert np.all(b >= 0) and a.flags["WRITEABLE"]


@pytest.mark.parametrize("dtype", [np.int32, np.int64])
def test_errors_are_the_general_path_s(learner, dtype):
    with pytest.raises(ValueError, match=r"shape \(4,\)"):
        learner.posterior(np.zeros(3, dtype=dtype))
    with pytest.raises(ValueError, match=r"shape \(4,\)"):
        learner.act(np.zeros(5, dtype=dtype))
    with pytest.raises(ValueError):
        learner.posterior(np.zeros((2, 4), dtype=dtype))
    with pytest.raises(ValueError):  # a state out of range for its sensor
        learner.posterior(np.array([0, 3, 0, 0], dtype=dtype))
    with pytest.raises(ValueError):
        learner.act(np.array([0, 0, -1, 0], dtype=dtype))


def test_int64_beyond_32_bits_is_refused(learner):
    with pytest.raises(ValueError, match=r"does not fit a 32-bit integer"):
        learner.posterior(np.array([0, 0, 0, 2**40], dtype=np.int64))
    with pytest.raises(ValueError, match=r"does not fit a 32-bit integer"):
        learner.act(np.array([-(2**40), 0, 0, 0], dtype=np.int64))
    with pytest.raises(TypeError):
        learner.posterior(np.zeros(4, dtype=np.float64))
