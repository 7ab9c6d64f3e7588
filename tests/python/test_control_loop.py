import numpy as np
import pytest

import rapidadapt as ra

FIELDS = {"time", "pose", "ranges", "states", "command", "demonstrated", "intended", "alternative", "teaching", "prior_kept", "prior_change",
          "kept", "change", "prior", "belief", "predicted", "action", "collisions"}


def policy_loop(rate_hz=20.0, pacing="virtual", seed=3):
    world = ra.World("static_obstacle", seed=seed)
    learner = ra.PolicyLearner(3, [2] * 8)
    teacher = ra.PolicyTeacher()
    return ra.ControlLoop(world, learner, teacher, rate_hz, pacing=pacing), learner


def test_run_returns_one_array_per_field():
    loop, learner = policy_loop()
    log = loop.run(10.0)
    assert set(log) == FIELDS
    assert log["time"].shape == (200,) and log["ranges"].shape == (200, 8) and log["belief"].shape == (200, 3)
    np.testing.assert_allclose(np.diff(log["time"]), 0.05, rtol=1e-9)
    np.testing.assert_allclose(log["belief"].sum(axis=1), 1.0, atol=1e-12)
    teaching = log["teaching"]
    assert (log["action"][teaching] == log["command"][teaching]).all()
    assert learner.prior_store.offers == teaching.sum()


def test_virtual_and_realtime_logs_are_identical():
    a, _ = policy_loop(rate_hz=100.0)
    b, _ = policy_loop(rate_hz=100.0, pacing="realtime")
    la, lb = a.run(0.5), b.run(0.5)
    for key in FIELDS:
        np.testing.assert_array_equal(la[key], lb[key], err_msg=key)
    assert b.lateness["ticks"] == 50 and b.lateness["max_us"] >= b.lateness["p99_us"] >= b.lateness["p50_us"] >= 0  # no timing assertion: lateness depends on the machine


def test_step_and_a_python_teacher():
    calls = []

    def user(t, world):
        calls.append(t)
        return 1 if world.states()[4] == 0 else 0  # turn left when sensor 5 is near

    world = ra.World("static_obstacle", seed=1)
    teacher = ra.FunctionTeacher(user)
    loop = ra.ControlLoop(world, ra.PolicyLearner(3, [2] * 8), teacher, 20.0)
    row = loop.step()
    assert row["time"].shape == (1,) and len(calls) == 1
    log = loop.run(5.0)
    assert len(calls) == 101 and (log["command"] >= 0).all()


def test_duty_cycle_lets_the_robot_drive_itself():
    loop, _ = policy_loop()
    loop.teacher.set_duty(10.0, 5.0)
    log = loop.run(40.0)
    own = ~log["teaching"]
    assert 0.4 < own.mean() < 0.6
    np.testing.assert_array_equal(log["action"][own], log["belief"][own].argmax(axis=1))


def test_builtin_scenarios_run():
    assert set(ra.scenario_names()) >= {"policy_static", "policy_dynamic", "preference_tjunction", "preference_corridor"}
    for name in ra.scenario_names():
        loop = ra.scenario(name, duration_s=5)
        log = loop.run(5.0)
        assert log["time"].size == round(5 * loop.rate_hz)


def test_loop_keeps_its_parts_alive():
    loop = ra.scenario("policy_static")
    import gc
    gc.collect()
    assert loop.run(1.0)["time"].size == 20 and loop.world.time > 0.9


def test_bad_loop_input():
    world = ra.World("static_obstacle")
    with pytest.raises(ValueError, match=r"\[1, 1000\]"):
        ra.ControlLoop(world, ra.PolicyLearner(3, [2] * 8), ra.PolicyTeacher(), 5000.0)
    with pytest.raises(ValueError, match="4 sensors"):
        ra.ControlLoop(world, ra.PolicyLearner(3, [2] * 4), ra.PolicyTeacher(), 20.0)
    with pytest.raises(ValueError, match="'virtual', 'realtime'"):
        ra.ControlLoop(world, ra.PolicyLearner(3, [2] * 8), ra.PolicyTeacher(), 20.0, pacing="fast")
    with pytest.raises(TypeError, match="has no method observe"):
        ra.ControlLoop(world, "learner", ra.PolicyTeacher(), 20.0)
    with pytest.raises(ValueError, match="neither a built-in scenario"):
        ra.scenario("no_such_scenario")
    loop, _ = policy_loop()
    with pytest.raises(ValueError, match=">= 0"):
        loop.run(-1.0)


class TableLearner:
    """A user-written learner (no base class): the last behavior demonstrated in each state, with
    a uniform belief where nothing was shown. The contract of design.md §4.10, duck-typed."""

    behaviors = 3

    def __init__(self):
        self.table: dict[tuple[int, ...], int] = {}
        self.observed = 0
        self.returned: list[bool] = []
        self.acted: list[int] = []

    def observe(self, states, b):
        key = tuple(int(s) for s in states)
        changed = self.table.get(key) != b
        self.table[key] = b
        self.observed += 1
        self.returned.append(changed)
        return changed  # the log's "kept"

    def posterior(self, states):
        bel = np.full(self.behaviors, 1.0 / self.behaviors)
        b = self.table.get(tuple(int(s) for s in states))
        if b is not None:
            bel[:] = 0.0
            bel[b] = 1.0
        return bel

    def act(self, states):
        self.acted.append(int(np.argmax(self.posterior(states))))
        return self.acted[-1]


def test_a_python_learner_drives_the_loop():
    """design.md §4.10: any object with behaviors, observe(states, b), posterior(states) and
    act(states) drives a ControlLoop; the log carries what it returned."""
    world = ra.World("static_obstacle", seed=2)
    teacher = ra.PolicyTeacher()
    teacher.set_duty(20.0, 10.0)  # teaches 10 s of every 20, then the learner drives
    learner = TableLearner()
    loop = ra.ControlLoop(world, learner, teacher, 20.0)
    log = loop.run(40.0)
    teaching = log["teaching"]
    assert learner.observed == teaching.sum() > 0
    # on every tick the person did not teach, the robot did what the Python learner's act() said
    own = ~teaching
    assert own.sum() > 100
    assert log["action"][own].tolist() == learner.acted
    # and where the state had been taught, that was the taught behavior (Bel one-hot)
    assert (log["belief"][teaching].max(axis=1) == 1.0).all()
    np.testing.assert_allclose(log["belief"].sum(axis=1), 1.0)
    assert log["prior_kept"][teaching].tolist() == learner.returned  # what observe() returned is the log's verdict
    assert 0 < sum(learner.returned) < len(learner.returned)
    assert np.isnan(log["prior"]).all()  # no prior() method: logged as NaN


def test_a_python_learner_that_breaks_the_contract_is_refused():
    class Bad(TableLearner):
        def posterior(self, states):
            return np.array([0.5, 0.6, 0.1])

    loop = ra.ControlLoop(ra.World("static_obstacle"), Bad(), ra.PolicyTeacher(), 20.0)
    with pytest.raises(ValueError, match="sums to"):
        loop.run(1.0)

    class WrongAct(TableLearner):
        def act(self, states):
            return 7

    teacher = ra.PolicyTeacher()
    teacher.set_duty(10.0, 0.0)  # never teaches: the robot acts from the first tick
    loop = ra.ControlLoop(ra.World("static_obstacle"), WrongAct(), teacher, 20.0)
    with pytest.raises(ValueError, match=r"act\(states\) = 7 is out of range"):
        loop.run(1.0)
