"""The public API of the compiled module says what it does: members whose docstring is only a
signature are counted and may not grow past a small allowance; signatures name Python classes,
never C++ types; the classes a user prints have a useful repr; the configs pickle (issue 16)."""
import inspect
import pickle
import re

import pytest

import rapidadapt as ra
from rapidadapt import _core

# Members still documented by their signature only (45 of 304 when this was written: BeliefNetwork,
# the learners' observe/prior/posterior methods, a few measures).
# Lower it as members get docstrings; never raise it.
ALLOWED_UNDOCUMENTED = 45

_SIGNATURE = re.compile(r"^(\w+\.)*\w+\(.*\)( -> .*)?$|^Overloaded function\.$|^\d+\. ")


def _text(obj):
    """The docstring without pybind11's signature lines."""
    if isinstance(obj, property):  # pybind11 puts a property's doc on the property, else its getter shows a signature
        obj = obj if (obj.__doc__ or "").strip() else obj.fget
    if isinstance(obj, (staticmethod, classmethod)):
        obj = obj.__func__
    doc = getattr(obj, "__doc__", None) or ""
    return " ".join(line for line in doc.strip().splitlines() if line.strip() and not _SIGNATURE.match(line.strip()))


def _public_members():
    for name in sorted(dir(_core)):
        if name.startswith("_"):
            continue
        obj = getattr(_core, name)
        if inspect.isclass(obj):
            if issubclass(obj, BaseException):
                continue  # exceptions: documented by their name and base
            yield name, obj
            for member, value in vars(obj).items():
                if not member.startswith("_") and (callable(value) or isinstance(value, (property, staticmethod))):
                    yield f"{name}.{member}", value
        elif callable(obj):
            yield name, obj


def test_few_public_members_have_only_a_signature():
    members = list(_public_members())
    undocumented = [name for name, obj in members if not _text(obj)]
    assert len(members) > 250
    assert len(undocumented) <= ALLOWED_UNDOCUMENTED, (
        f"{len(undocumented)} of {len(members)} public members have no docstring (allowed {ALLOWED_UNDOCUMENTED}): "
        f"{undocumented}")


def test_the_new_docstrings_say_units_and_shapes():
    assert "(n,)" in _text(ra.World.ranges) and "[m]" in _text(ra.World.ranges)
    assert "[m/s]" in _text(ra.WorldConfig.speed) and "[deg/s]" in _text(ra.WorldConfig.turn_rate_deg)
    assert "theta" in _text(ra.SignificanceConfig.theta)
    assert "'-'" in _text(ra.scenario_names) and "alias" in _text(ra.canonical_scenario_name)


def test_signatures_name_python_classes_not_cpp_types():
    leaks = [name for name, obj in _public_members() if "rapidadapt::" in (getattr(obj, "__doc__", None) or "")
             or (isinstance(obj, property) and "rapidadapt::" in (obj.fget.__doc__ or ""))]
    assert not leaks, leaks
    assert "-> rapidadapt._core.BeliefNetwork" in ra.PolicyLearner.to_network.__doc__


def test_world_config_teachers_and_loop_print_what_they_hold():
    world = ra.World("static_obstacle", seed=3)
    text = repr(world)
    assert text.startswith("World('static_obstacle', seed=3, time=0.0, pose=(") and "8 sensors, 3 behaviors" in text
    assert repr(ra.WorldConfig(speed=0.3)).startswith("WorldConfig(speed=0.3, turn_rate_deg=15.0, ")
    assert "SensorLayout(8 sensors, max_range=5.0" in repr(ra.WorldConfig())
    teacher = ra.PolicyTeacher(near=0.8)
    assert repr(teacher) == "PolicyTeacher(policies='near', near=0.8, policy now='avoid', steps=0)"
    assert repr(ra.PreferenceTeacher([(0, "right"), (75, "left")], teaches="junctions")) == (
        "PreferenceTeacher(schedule=[(0.0, 2), (75.0, 1)], teaches='junctions', trials=0, steps=0)")
    loop = ra.scenario("preference_corridor")
    loop.run_ticks(4)
    assert repr(loop) == "ControlLoop(world='corridor', rate_hz=20.0, pacing='virtual', ticks=4, time=0.2)"
    assert repr(ra.Scenario("policy-static")).startswith("Scenario('policy_static', arena='static_obstacle_6m', seed=1")


@pytest.mark.parametrize("config", [
    ra.SignificanceConfig(theta=1e-4, u=0.3, criterion="observed", liveness=False, forget="none", capacity=7,
                          estimator="ml"),
    ra.KeepAll(estimator="ml"), ra.Window(22), ra.Forgetting(0.9),
    ra.StateLearnerConfig(capacity=64, modes=2),
])
def test_rules_and_configs_pickle_to_equal_values(config):
    copy = pickle.loads(pickle.dumps(config))
    assert type(copy) is type(config) and repr(copy) == repr(config)


def test_world_config_pickles_with_its_sensors_and_discretizer():
    config = ra.WorldConfig(speed=0.3, turn_rate_deg=45, sensors=ra.SensorLayout([90, 0, -90], max_range=3, noise_std=0.01),
                            discretizer=ra.Discretizer([[0.5], [1.0, 2.0], [0.7]]))
    copy = pickle.loads(pickle.dumps(config))
    assert (copy.speed, copy.turn_rate_deg) == (0.3, 45.0)
    assert copy.sensors.angles_deg == [90.0, 0.0, -90.0] and copy.sensors.max_range == 3.0
    assert copy.sensors.noise_std == 0.01
    assert [copy.discretizer.thresholds(i) for i in range(3)] == [[0.5], [1.0, 2.0], [0.7]]
    shared = pickle.loads(pickle.dumps(ra.Discretizer([1.0, 2.5])))
    assert shared.shared and shared.thresholds() == [1.0, 2.5]
    # the copy builds the same world
    a, b = ra.World("static_obstacle", seed=2, config=config), ra.World("static_obstacle", seed=2, config=copy)
    a.advance(0.5), b.advance(0.5)
    assert list(a.ranges()) == list(b.ranges())
