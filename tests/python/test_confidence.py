"""confidence / confidence_change against independent references: scipy's betainc where the
difference is well conditioned, mpmath at 50 digits everywhere (down to 1e-300, alpha up to 1e6)."""
import math

import mpmath as mp
import numpy as np
import pytest
from scipy.special import betainc

import rapidadapt as ra

mp.mp.dps = 50


def reference_change(alpha, j, u):
    """dC_k in high precision from the incomplete-beta recurrence, not from our code path."""
    a = [mp.mpf(float(v)) for v in alpha]
    total = sum(a)
    x, y = 1 - mp.mpf(float(u)), mp.mpf(float(u))
    out = []
    for k, ak in enumerate(a):
        bk = total - ak
        log_term = ak * mp.log(x) + bk * mp.log(y) - (mp.loggamma(ak) + mp.loggamma(bk) - mp.loggamma(ak + bk))
        out.append(mp.exp(log_term) / ak if k == j else -mp.exp(log_term) / bk)
    return out


def test_closed_form_equals_betainc_differences_where_well_conditioned():
    rng = np.random.default_rng(1)
    checked = 0
    for _ in range(500):
        m = int(rng.integers(2, 10))
        alpha = rng.uniform(0.5, 40.0, m)
        u = float(rng.uniform(0.05, 0.5))
        j = int(rng.integers(m))
        rest = alpha.sum() - alpha
        # C_k = 1 - I_{1-u}(a, b) = I_u(b, a), evaluated directly so that no digit is lost before
        # the difference; the difference itself is trusted only where it keeps >= 10 digits.
        before = betainc(rest, alpha, u)
        bumped = alpha.copy()
        bumped[j] += 1
        after = betainc(bumped.sum() - bumped, bumped, u)
        diff = after - before
        ours = ra.confidence_change(alpha, j, u)
        good = np.abs(diff) > 1e-6 * np.maximum(before, after)
        np.testing.assert_allclose(ours[good], diff[good], rtol=1e-7)
        checked += good.sum()
    assert checked > 1000


def relative_errors(alpha, j, u):
    """|ours - mpmath| / |mpmath| per element of the change vector; an element mpmath puts below
    1e-300 must come back below 1e-290 and is not counted."""
    ours = ra.confidence_change(alpha, j, u)
    errors = []
    for k, ref in enumerate(reference_change(alpha, j, u)):
        if abs(ref) < mp.mpf("1e-300"):
            assert abs(ours[k]) < 1e-290
            continue
        errors.append(float(abs((ours[k] - ref) / ref)))
    return errors


@pytest.mark.parametrize("m", [2, 3, 8, 64])
def test_closed_form_is_exact_to_1e12_against_mpmath(m):
    rng = np.random.default_rng(m)
    worst, counted = 0.0, 0
    for trial in range(120):
        scale = 10 ** rng.uniform(0, 6)
        alpha = np.floor(rng.uniform(0, scale, m)) + 1 if trial % 2 else rng.uniform(1e-3, scale, m)
        u = [0.5, 0.3, 0.1, 0.02][trial % 4]
        j = int(rng.integers(m))
        errors = relative_errors(alpha, j, u)
        worst = max([worst, *errors])
        counted += len(errors)
    assert counted > 0
    assert worst < 1e-12


def test_non_integer_alpha_to_1e12_over_a_grid():
    """Non-integer alpha take the vector path (design.md §4.2): tiny (2^-20) to large (1e12) alpha,
    C near 1 (one large alpha beside small ones), u from 1/2 to 1e-8, m = 2..16, against mpmath."""
    rng = np.random.default_rng(18)
    worst, counted = 0.0, 0
    for trial in range(240):
        m = [2, 3, 4, 6, 9, 16][trial % 6]
        kind = trial // 6 % 5
        r = rng.random(m)
        alpha = [1.0 + 30.0 * r,                         # a store's alphas, fractional
                 10.0 ** (-6.0 + 18.0 * r),              # 1e-6 .. 1e12
                 np.where(np.arange(m) == 0, 50.0 + 5e3 * r, 0.5 + 2.0 * r),  # C_0 near 1
                 2.0 ** -20 * (1.0 + r),                 # the smallest alphas of the domain
                 1e5 * (1.0 + r)][kind]                  # large, near the mode
        u = [0.5, 0.3, 0.1, 1e-3, 1e-8][trial % 5]
        j = int(rng.integers(m))
        errors = relative_errors(alpha, j, u)
        worst = max([worst, *errors])
        counted += len(errors)
    assert counted > 500
    assert worst < 1e-12


def test_extreme_alpha_and_tiny_changes():
    cases = [
        ([1e6, 1e6], 0, 0.5),
        ([1e6, 999_000.0, 3.0], 1, 0.5),
        ([400.0, 1.0, 1.0], 0, 0.5),
        ([2000.0, 1.0], 0, 0.3),
        ([3.0, 5e5, 7.0, 1e6], 2, 0.02),
    ]
    for alpha, j, u in cases:
        ours = ra.confidence_change(np.array(alpha), j, u)
        for k, ref in enumerate(reference_change(alpha, j, u)):
            if abs(ref) >= mp.mpf("1e-300"):
                assert float(abs((ours[k] - ref) / ref)) < 1e-12, (alpha, j, u, k)


def test_difference_of_confidences_loses_what_the_closed_form_keeps():
    alpha = np.array([400.0, 1.0, 1.0])
    bumped = alpha + np.array([1.0, 0, 0])
    assert ra.confidence(bumped, 0.5)[0] - ra.confidence(alpha, 0.5)[0] == 0.0
    change = ra.confidence_change(alpha, 0, 0.5)[0]
    assert change == pytest.approx(math.ldexp(401.0, -402), rel=1e-14)  # analytic, ~3.9e-119


def test_confidence_against_scipy_and_mpmath():
    rng = np.random.default_rng(5)
    for _ in range(200):
        m = int(rng.integers(2, 12))
        alpha = rng.uniform(0.3, 50.0, m)
        u = float(rng.uniform(0.01, 0.5))
        ours = ra.confidence(alpha, u)
        np.testing.assert_allclose(ours, betainc(alpha.sum() - alpha, alpha, u), rtol=1e-12, atol=1e-300)
    for alpha, u in (([1e6, 1e6], 0.5), ([5e5, 5e5 + 2000.0, 10.0], 0.5), ([3e5, 7e5], 0.3)):
        a = np.array(alpha)
        ours = ra.confidence(a, u)
        for k in range(len(a)):
            ref = beta_cdf_by_quadrature(a.sum() - a[k], a[k], u)
            if ref > mp.mpf("1e-300"):
                assert float(abs((ours[k] - ref) / ref)) < 1e-11, (alpha, k)
            else:
                assert ours[k] < 1e-290


def beta_cdf_by_quadrature(p, q, u):
    """I_u(p, q) = integral_0^u of the Beta(p, q) density, by mpmath quadrature on a grid of
    widths around the (sharp, for large p and q) peak; independent of every incomplete-beta code."""
    p, q, u = mp.mpf(float(p)), mp.mpf(float(q)), mp.mpf(float(u))
    log_norm = mp.loggamma(p + q) - mp.loggamma(p) - mp.loggamma(q)
    density = lambda t: mp.exp(log_norm + (p - 1) * mp.log(t) + (q - 1) * mp.log1p(-t))
    mode = (p - 1) / (p + q - 2)
    sigma = mp.sqrt(p * q / (p + q) ** 3)
    points = sorted({mp.mpf(0)} | {t for t in (mode + s * sigma for s in range(-60, 61, 2)) if 0 < t < u} | {u})
    return mp.quad(density, points)


def test_properties_sum_sign_and_permutation():
    alpha = np.array([4.0, 9.0])
    assert ra.confidence(alpha, 0.5).sum() == pytest.approx(1.0, abs=1e-15)
    alpha = np.array([3.0, 1.5, 7.0, 2.0])
    change = ra.confidence_change(alpha, 2, 0.4)
    assert change[2] > 0 and (np.delete(change, 2) < 0).all()
    perm = np.array([2, 0, 3, 1])
    np.testing.assert_array_equal(ra.confidence_change(alpha[perm], 0, 0.4), change[perm])
    assert ra.confidence(alpha, 0.5).sum() <= 1.0  # disjoint regions


def test_batch_rows_equal_single_calls():
    rng = np.random.default_rng(9)
    alpha = rng.uniform(1, 30, (50, 4))
    j = rng.integers(0, 4, 50)
    batch = ra.confidence_change(alpha, j, 0.5)
    for r in range(50):
        np.testing.assert_array_equal(batch[r], ra.confidence_change(alpha[r], int(j[r]), 0.5))
    np.testing.assert_array_equal(ra.confidence(alpha, 0.3)[7], ra.confidence(alpha[7], 0.3))


def test_integer_alpha_exact_paths_to_1e12_at_their_limits():
    """Integer alpha take the exact paths up to alpha_0 = 1024 (design.md §4.2): plain doubles to
    170, every factor as m * 2^e beyond, the log path where a change falls below 2^-1000. Both
    sides of each limit, and changes near 2^-1000 (alpha = (1000 .. 1022, 1, 1), u = 1/2), against
    mpmath."""
    rng = np.random.default_rng(1024)
    cases = [([a, 1.0, 1.0], 0, 0.5) for a in range(985, 1023)]
    cases += [([a, 1.0, 1.0], 1, 0.5) for a in range(985, 1023)]
    for total in (169, 170, 171, 172, 500, 1023, 1024, 1025, 1100):
        for _ in range(12):
            m = int(rng.integers(2, 6))
            alpha = 1.0 + rng.multinomial(total - m, np.ones(m) / m).astype(float)
            cases.append((list(alpha), int(rng.integers(m)), float(rng.choice([0.5, 0.3, 0.1, 0.02]))))
    worst, counted = 0.0, 0
    for alpha, j, u in cases:
        errors = relative_errors(np.array(alpha), j, u)
        worst = max([worst, *errors])
        counted += len(errors)
    assert counted > 300
    assert worst < 1e-12


@pytest.mark.parametrize("alpha", [
    [7.0, 3.0, 12.0, 1.0],             # exact, alpha_0 <= 170
    [300.0, 41.0, 2.0, 500.0],         # exact, 170 < alpha_0 <= 1024
    [7.25, 30.5, 1.75, 900.5],         # vector path, non-integer
    [20000.0, 3.0, 55555.0, 1234.0],   # vector path, integer with alpha_0 > 1024
])
def test_permuting_the_other_components_permutes_their_changes(alpha):
    alpha = np.array(alpha)
    j = 1
    others = [0, 2, 3]
    for u in (0.5, 0.2):
        change = ra.confidence_change(alpha, j, u)
        for order in ([2, 0, 3], [3, 2, 0], [0, 3, 2]):
            permuted = alpha.copy()
            permuted[others] = alpha[order]
            got = ra.confidence_change(permuted, j, u)
            np.testing.assert_allclose(got[j], change[j], rtol=1e-13, atol=0)
            np.testing.assert_allclose(got[others], change[order], rtol=1e-13, atol=0)
