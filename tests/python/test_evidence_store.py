import itertools

import numpy as np
import pytest

import rapidadapt as ra


def teach(store, behavior, times):
    return store.offer_batch(np.full(times, behavior))


def offers_until_argmax(store, behavior, limit):
    for i in range(1, limit + 1):
        store.offer(behavior)
        counts = store.counts()
        if counts.argmax() == behavior and (counts == counts.max()).sum() == 1:
            return i
    return -1


def test_thesis_lockout_and_the_default_rule():
    thesis = ra.SignificanceConfig(criterion="observed", liveness=False, theta=1e-6, u=0.5)
    locked = ra.EvidenceStore(3, thesis)
    teach(locked, 0, 2000)
    verdicts = teach(locked, 1, 2000)
    assert not verdicts["kept"].any()
    assert verdicts["change"].max() < 1e-6  # E ~ 7e-7: every "left" is below theta
    assert locked.counts()[1] == 0

    default = ra.EvidenceStore(3, ra.SignificanceConfig())
    teach(default, 0, 2000)
    assert offers_until_argmax(default, 1, 2000) > 0


@pytest.mark.parametrize("criterion", ["observed", "decision"])
def test_liveness_grid(criterion):
    for theta, u, m in itertools.product([1e-12, 1e-6, 1e-3, 0.1], [0.5, 0.3, 0.1, 0.02], [2, 3, 5, 8, 16]):
        store = ra.EvidenceStore(m, ra.SignificanceConfig(theta=theta, u=u, criterion=criterion))
        teach(store, 0, 3000)
        took = offers_until_argmax(store, m - 1, 100_000)
        assert took > 0, (theta, u, m)
        teach(store, m - 1, 200)
        assert store.counts().argmax() == m - 1


def test_bounded_store_and_adaptation_independent_of_previous_duration():
    minute, hour = 20 * 60, 20 * 3600
    short, long = ra.EvidenceStore(3), ra.EvidenceStore(3)
    teach(short, 0, minute)
    teach(long, 0, hour)
    assert long.total == short.total < 40
    assert offers_until_argmax(short, 2, hour) == offers_until_argmax(long, 2, hour)

    all_short, all_long = ra.EvidenceStore(3, ra.KeepAll()), ra.EvidenceStore(3, ra.KeepAll())
    teach(all_short, 0, minute)
    teach(all_long, 0, hour)
    assert offers_until_argmax(all_short, 2, 3 * hour) == minute + 1
    assert offers_until_argmax(all_long, 2, 3 * hour) == hour + 1


def test_verdicts_report_kept_change_and_eviction():
    store = ra.EvidenceStore(3)
    teach(store, 0, 100)
    v = store.offer(2)
    assert v.kept and v.evicted == 0 and v.change >= 1e-6
    assert store.offer(0).evicted in (None, 2)
    data = store.data()
    assert data.shape[1] == 2 and data[:, 1].tolist() == sorted(data[:, 1].tolist())
    assert store.offers == 102
    quiet = ra.EvidenceStore(3)
    teach(quiet, 0, 100)
    assert quiet.offer(0).evicted is None and not quiet.offer(0).kept


def test_window_forgetting_capacity():
    window = ra.EvidenceStore(3, ra.Window(10))
    teach(window, 0, 50)
    teach(window, 1, 4)
    np.testing.assert_array_equal(window.counts(), [6, 4, 0])
    assert np.isnan(window.offer(2).change)
    forgetting = ra.EvidenceStore(2, ra.Forgetting(0.5))
    teach(forgetting, 0, 60)
    assert forgetting.counts()[0] == pytest.approx(2.0)
    capped = ra.EvidenceStore(2, ra.SignificanceConfig(capacity=5))
    teach(capped, 0, 100)
    assert capped.total == 5 and len(capped.data()) == 5


def test_offer_batch_equals_single_offers():
    rng = np.random.default_rng(4)
    seq = np.repeat(rng.integers(0, 4, 40), rng.integers(1, 60, 40))
    a, b = ra.EvidenceStore(4), ra.EvidenceStore(4)
    batch = a.offer_batch(seq)
    singles = [b.offer(int(j)) for j in seq]
    assert batch["kept"].tolist() == [v.kept for v in singles]
    np.testing.assert_array_equal(batch["change"], [v.change for v in singles])
    assert batch["evicted"].tolist() == [-1 if v.evicted is None else v.evicted for v in singles]
    np.testing.assert_array_equal(a.counts(), b.counts())
