"""Issue 7 item 1 and issue 18: the exact confidence change against scipy.special.betainc differences.

One *evaluation* is one (alpha, j, u) -> the full change vector dC (m = 3 entries): what the
evidence store computes for every offered datum. We report ns per evaluation and ns per element
(= per evaluation / m). scipy computes the same vector as C(alpha + e_j) - C(alpha), with
C_k = I_u(alpha_0 - alpha_k, alpha_k): two betainc calls per element. Where alpha are not small
integers (the vector path, design.md §4.2, issue 18's <= 30 ns goal) every evaluation path is also
timed forced on the same rows, interleaved with ours: the scalar log path (what ran before) and
the vector path's compiled copies.
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from protocol import median, parse_args, row, write_rows  # noqa: E402
from timing import paired_blocks  # noqa: E402

import rapidadapt as ra  # noqa: E402
from rapidadapt import _bench, _core  # noqa: E402

M = 3
U = 0.5
CPP_TARGET_NS = 50.0           # issue 7: the exact change, alpha = 1 + counts
NON_INTEGER_TARGET_NS = 30.0   # issue 18: alpha that are not small integers (the vector path)
PYTHON_TARGET_RATIO = 4.0
PATH_LABELS = {  # the evaluation paths time_confidence_change_ns can force (design.md §4.2)
    "log": "scalar log path (libm log/exp/lgamma; the path before issue 18)",
    "baseline": "vector path, baseline copy (two doubles a vector: SSE2)",
    "avx2": "vector path, AVX2 + FMA copy (four doubles a vector)",
}


def regimes(n: int, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """alpha (n, 3) per regime. 'store-typical' is what the learners see: 1 + counts of a bounded
    store (about 22 data for theta = 1e-6, u = 0.5)."""
    counts = rng.multinomial(22, [0.6, 0.3, 0.1], size=n).astype(float)
    near_one = np.column_stack([rng.integers(100, 1001, n), np.ones(n), np.ones(n)]).astype(float)
    return {
        "store-typical: alpha = 1 + counts, 22 data": 1.0 + counts,
        "C near 1: alpha = (100..1000, 1, 1)": near_one,
        "real alpha in [1, 1e3]": rng.uniform(1.0, 1e3, (n, M)),
        "real alpha in [1, 30] (fractional counts)": rng.uniform(1.0, 30.0, (n, M)),
        "integer alpha in [1, 1e5]": np.floor(rng.uniform(1.0, 1e5, (n, M))),
    }


def exact_integer_path(alpha: np.ndarray) -> bool:
    """True when every row takes the exact integer path: integer alpha, alpha_0 <= 1024."""
    return bool(np.all(alpha == np.floor(alpha)) and alpha.sum(axis=1).max() <= 1024)


def scipy_change(alpha: np.ndarray, j: np.ndarray, u: float) -> np.ndarray:
    from scipy.special import betainc
    before = betainc(alpha.sum(1, keepdims=True) - alpha, alpha, u)
    bumped = alpha.copy()
    bumped[np.arange(len(alpha)), j] += 1.0
    return betainc(bumped.sum(1, keepdims=True) - bumped, bumped, u) - before


def scipy_scalar_change(alpha: np.ndarray, j: np.ndarray, u: float) -> list[float]:
    from scipy.special import betainc
    out = []
    for a, jj in zip(alpha.tolist(), j.tolist()):
        total = sum(a)
        for k, ak in enumerate(a):
            before = betainc(total - ak, ak, u)
            after = betainc(total - ak, ak + 1.0, u) if k == jj else betainc(total + 1.0 - ak, ak, u)
            out.append(after - before)
    return out


def time_regime(name, alpha, j, blocks, cpp_repeats, scalar_rows):
    """Two tables: from C++ (timing kernel), and from Python (ours batched vs scipy)."""
    n = alpha.shape[0]
    # Where the vector path runs, also each path forced (scalar log path, both vector copies),
    # interleaved with ours block by block (the order reversed every other block): ratios pair by pair.
    integer = exact_integer_path(alpha)
    paths = ["automatic"] + ([] if integer else [p for p in _bench.confidence_paths() if p != "automatic"])
    samples = {p: [] for p in paths}
    for block in range(blocks):
        for path in (paths if block % 2 == 0 else paths[::-1]):
            samples[path].append(_bench.time_confidence_change_ns(alpha, j, U, cpp_repeats, path))
    cpp = samples["automatic"]
    target = CPP_TARGET_NS if name.startswith(("store-typical", "C near 1", "integer")) else NON_INTEGER_TARGET_NS
    cpp_bench = f"confidence change from C++, {name}"
    where = "exact integer path" if integer else "vector path, " + ("AVX2" if "avx2" in paths else "baseline")
    rows = [
        row(cpp_bench, "rapidadapt C++, per evaluation (m = 3)", "ns", cpp, 1.0, f"<= {target:g} ns",
            median(cpp) <= target, f"loop inside C++ (core_timing.cpp); median of blocks; {where} on this CPU"),
        row(cpp_bench, "rapidadapt C++, per element", "ns", [t / M for t in cpp], None, None, None,
            "per evaluation / m"),
    ]
    for path in paths[1:]:
        ratio = median([t / o for t, o in zip(samples[path], cpp)])
        rows.append(row(cpp_bench, f"rapidadapt C++, {PATH_LABELS[path]}, forced", "ns", samples[path], ratio,
                        None, None, "same rows, interleaved with ours; ratio = this path / ours, pair by pair"))
    small_a, small_j = alpha[:scalar_rows], j[:scalar_rows]
    ours_t, theirs_t, ratios = paired_blocks(
        lambda: ra.confidence_change(alpha, j, U),
        {"scipy vectorized": lambda: scipy_change(alpha, j, U)},
        blocks)
    # scipy scalar is far slower: timed on fewer rows, paired against ours on the same rows.
    ours_s, scalar_t, scalar_ratio = paired_blocks(
        lambda: ra.confidence_change(small_a, small_j, U),
        {"scipy scalar": lambda: scipy_scalar_change(small_a, small_j, U)},
        max(3, blocks // 3))
    per_element = 1e9 / (n * M)
    ratio_vec = median(ratios["scipy vectorized"])
    py_bench = f"confidence change from Python, per element, {name}"
    rows += [
        row(py_bench, "rapidadapt ra.confidence_change(alpha (N, 3), j, u)", "ns",
            [t * per_element for t in ours_t], 1.0, f">= {PYTHON_TARGET_RATIO:g}x faster than scipy vectorized",
            ratio_vec >= PYTHON_TARGET_RATIO, f"N = {n} rows per call"),
        row(py_bench, "scipy.special.betainc difference, vectorized", "ns",
            [t * per_element for t in theirs_t["scipy vectorized"]], ratio_vec, None, None,
            "C(alpha + e_j) - C(alpha), two betainc arrays"),
        row(py_bench, "scipy.special.betainc difference, scalar calls", "ns",
            [t * 1e9 / (scalar_rows * M) for t in scalar_t["scipy scalar"]], median(scalar_ratio["scipy scalar"]),
            None, None, f"Python loop over {scalar_rows} rows; ratio paired with ours on the same rows"),
    ]
    return rows


def agreement(alphas: dict[str, np.ndarray], j: np.ndarray) -> dict:
    """Largest relative difference to scipy where the betainc difference keeps >= 10 digits and
    both confidences are far from underflow (betainc itself loses digits below ~1e-250). Where
    the two still disagree by more than 1e-7, mpmath says which one is right."""
    from scipy.special import betainc
    worst, checked, disputed, ours_right = 0.0, 0, 0, 0
    for alpha in alphas.values():
        ours = ra.confidence_change(alpha, j, U)
        theirs = scipy_change(alpha, j, U)
        before = betainc(alpha.sum(1, keepdims=True) - alpha, alpha, U)
        after = theirs + before
        good = np.abs(theirs) > 1e-6 * np.maximum(before, after)
        good &= np.minimum(before, after) > 1e-250
        rel = np.zeros_like(ours)
        rel[good] = np.abs(ours[good] - theirs[good]) / np.abs(theirs[good])
        worst = max(worst, float(rel.max()))
        checked += int(good.sum())
        with np.errstate(divide="ignore", invalid="ignore"):
            loose = np.abs(ours - theirs) > 1e-7 * np.abs(theirs)
        for r, k in list(zip(*np.nonzero(loose & (np.abs(theirs) > 1e-300))))[:50]:
            exact = float(mpmath_change(tuple(alpha[r]), int(j[r]), U)[k])
            disputed += 1
            ours_right += abs(ours[r, k] - exact) < abs(theirs[r, k] - exact)
    return row("agreement with scipy where the difference is well conditioned", "max |ours - scipy| / |scipy|",
               "rel. error", [worst], None, "<= 1e-7", worst <= 1e-7,
               f"{checked} elements with |dC| > 1e-6 C and C > 1e-250; elsewhere {disputed} elements differ by more "
               f"than 1e-7 (up to 50 per regime checked), and mpmath (50 digits) sides with ours in {ours_right}")


ACCURACY_CASES = [  # (alpha, j, u): C_j near 1, so the exact change is far below C's last digit
    ((400.0, 1.0, 1.0), 0, 0.5),
    ((60.0, 1.0, 1.0), 0, 0.5),
    ((1000.0, 2.0, 1.0), 0, 0.5),
    ((200.0, 3.0, 2.0), 0, 0.3),
    ((1000.0, 1.0), 0, 0.5),
    ((23.0, 1.0, 1.0), 0, 0.5),
    ((50.0, 1.0, 1.0), 1, 0.5),
    ((1e5, 1e5 - 500.0, 3.0), 0, 0.5),
    # both sides of the integer fast paths' limits (alpha_0 = 170 | 171 and 1024 | 1025)
    ((100.0, 50.0, 20.0), 0, 0.3),
    ((100.0, 50.0, 21.0), 1, 0.3),
    ((600.0, 400.0, 24.0), 0, 0.5),
    ((600.0, 400.0, 25.0), 2, 0.5),
    # changes near 2^-1000, where the exact path for alpha_0 > 170 hands over to the log path
    ((985.0, 1.0, 1.0), 1, 0.5),
    ((992.0, 1.0, 1.0), 2, 0.5),
]


NON_INTEGER_CASES = [  # (alpha, j, u): alpha that take the vector path (design.md §4.2)
    ((400.5, 1.25, 1.0), 0, 0.5),          # C near 1
    ((60.25, 1.5, 1.5), 0, 0.5),
    ((2.5e-6, 3.7, 12.1), 1, 0.3),          # an alpha near the domain's smallest
    ((1e5 + 0.5, 1e5 - 499.5, 3.25), 0, 0.5),  # large, near the mode
    ((654321.5, 612345.25, 3.5), 2, 0.5),   # large; the change near 1e-300
    ((7.3, 2.2, 11.9, 0.6), 3, 0.1),
    ((1e12 + 0.5, 1e12, 1.5), 0, 0.5),      # very large
    ((13.7, 4.1, 0.9), 0, 1e-3),
    ((2.5, 3.5, 1.25), 2, 1e-8),
    ((1234.5, 987.25), 1, 0.3),
]


def mpmath_change(alpha, j, u):
    import mpmath as mp
    with mp.workdps(50):
        a = [mp.mpf(v) for v in alpha]
        total = sum(a)
        x, y = 1 - mp.mpf(u), mp.mpf(u)
        out = []
        for k, ak in enumerate(a):
            bk = total - ak
            log_term = ak * mp.log(x) + bk * mp.log(y) - (mp.loggamma(ak) + mp.loggamma(bk) - mp.loggamma(ak + bk))
            out.append(mp.exp(log_term) / ak if k == j else -mp.exp(log_term) / bk)
        return out


def accuracy(cases=ACCURACY_CASES,
             bench="accuracy against mpmath (50 digits) where the change is tiny (C near 1), and at the fast paths' limits"
             ) -> list[dict]:
    """Relative error of every element against mpmath at 50 digits, over the cases (elements whose
    exact value is below 1e-300 are skipped)."""
    errors = {"ours": [], "scipy vectorized": [], "scipy scalar": []}
    lost = {name: 0 for name in errors}
    detail = []
    for alpha, j, u in cases:
        a = np.array([alpha])
        jj = np.array([j])
        results = {
            "ours": ra.confidence_change(a, jj, u)[0],
            "scipy vectorized": scipy_change(a, jj, u)[0],
            "scipy scalar": np.array(scipy_scalar_change(a, jj, u)),
        }
        ref = mpmath_change(alpha, j, u)
        for name, values in results.items():
            for k, r in enumerate(ref):
                if abs(r) < 1e-300:  # not representable as a normal double: no claim either way
                    continue
                rel = float(abs((values[k] - r) / r))
                errors[name].append(rel)
                lost[name] += rel > 1e-10
        detail.append(f"{alpha}: exact {float(ref[j]):.3g}, scipy {results['scipy vectorized'][j]:.3g}")
    n = len(errors["ours"])
    rows = []
    for name, label in (("ours", "rapidadapt (closed form)"), ("scipy vectorized", "scipy betainc difference, vectorized"),
                        ("scipy scalar", "scipy betainc difference, scalar calls")):
        rows.append(row(bench, label, "rel. error", errors[name], None,
                        "<= 1e-12 (ours)" if name == "ours" else None,
                        max(errors[name]) <= 1e-12 if name == "ours" else None,
                        f"{lost[name]} of {n} elements with fewer than 10 correct digits"
                        + ("; " + "; ".join(detail[:3]) if name == "scipy vectorized" else "")))
    return rows


def main() -> None:
    args = parse_args(__doc__.splitlines()[0])
    rng = np.random.default_rng(7)
    n = 300 if args.quick else 4000
    blocks = 3 if args.quick else 15
    cpp_repeats = 5 if args.quick else 100
    scalar_rows = 20 if args.quick else 200
    alphas = regimes(n, rng)
    j = rng.integers(0, M, n)
    rows = []
    for name, alpha in alphas.items():
        rows += time_regime(name, alpha, j, blocks, cpp_repeats, scalar_rows)
    rows.append(agreement(alphas, j))
    rows += accuracy()
    rows += accuracy(NON_INTEGER_CASES, "accuracy against mpmath (50 digits), non-integer alpha (the vector path)")
    write_rows(rows, args.json)


if __name__ == "__main__":
    main()
