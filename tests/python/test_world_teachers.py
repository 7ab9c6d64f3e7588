"""Simulated users from Python: the scripted teachers and Python callables."""
import math

import pytest

import rapidadapt as ra


def tick(world, teacher, dt=0.05):
    b = teacher.command(world.time, world)
    world.apply(0 if b is None else b)
    world.advance(dt)
    if teacher.episode_over(world.time, world):
        world.restart()


def test_preference_teacher_completes_trials_without_collision():
    w = ra.World("t_junction")
    t = ra.PreferenceTeacher([(0.0, "right"), (500.0, "left")])
    turns = []
    while t.trials < 10 and w.time < 2000:
        before = t.trials
        tick(w, t)
        if t.trials != before:
            turns.append(t.last_turn)
    assert t.trials == 10 and t.failures == 0
    assert w.collisions == 0
    assert ra.World.RIGHT in turns and ra.World.LEFT in turns
    assert turns == sorted(turns, reverse=True)  # right (2) first, then left (1)


def test_policy_teacher_schedule_and_names():
    t = ra.PolicyTeacher()
    assert t.policy(0) == "avoid" and t.policy(200) == "approach"
    w = ra.World("static_obstacle")
    w.place(4.0, 2.8, math.pi / 2 - 0.8)  # near: +50 and +30 degrees
    assert ra.PolicyTeacher.act("avoid", w) == ra.World.RIGHT
    assert ra.PolicyTeacher.act(ra.Policy.approach, w) == ra.World.LEFT
    with pytest.raises(ValueError, match="allowed: avoid, approach"):
        ra.PolicyTeacher([(0, "dodge")])
    with pytest.raises(ValueError, match="allowed: forward, left, right"):
        ra.PreferenceTeacher([(0, "up")])


def test_avoid_is_collision_free_for_ten_minutes():
    w = ra.World("static_obstacle")
    t = ra.PolicyTeacher([(0, "avoid")])
    for _ in range(20 * 600):
        tick(w, t)
    assert w.collisions == 0


def test_approach_reaches_the_obstacle():
    w = ra.World("static_obstacle")
    t = ra.PolicyTeacher([(0, "approach")])
    for _ in range(20 * 120):
        tick(w, t)
        if w.collisions:
            break
    x, y, _ = w.pose()
    assert w.collisions >= 1
    assert max(abs(x - 4.0), abs(y - 4.0)) - 0.5 < 0.3


def test_python_callables_and_subclasses_as_teachers():
    w = ra.World("static_obstacle")
    seen = []

    def user(t, world):
        seen.append(world.pose())
        return None if t < 1.0 else ra.World.LEFT

    f = ra.FunctionTeacher(user)
    assert f.command(0.0, w) is None
    assert f.command(2.0, w) == ra.World.LEFT
    assert len(seen) == 2

    class Stubborn(ra.Teacher):
        def decide(self, t, world):
            return ra.World.RIGHT

    s = Stubborn(seed=1)
    s.set_error_rate(0.5)
    out = [s.command(0.0, w) for _ in range(2000)]
    assert 800 < sum(b != ra.World.RIGHT for b in out) < 1200
    s.set_duty(10.0, 2.0)
    assert s.command(1.0, w) is not None
    assert s.command(5.0, w) is None
    with pytest.raises(ValueError, match="probability"):
        s.set_error_rate(-0.1)

    class Broken(ra.Teacher):
        def decide(self, t, world):
            raise KeyError("boom")

    with pytest.raises(KeyError):
        Broken().command(0.0, w)
