"""The significance learner as a streaming classifier, with river's interface (issue 20,
design.md §4.13).

``SignificanceNB`` is a naive Bayes over discrete features whose counts are the data kept by the
C++ evidence stores (design.md §4.4–4.7): one ``rapidadapt.PolicyLearner`` whose "behaviors" are
the classes and whose "sensors" are the features. It learns one datum at a time
(``learn_one(x, y)``), predicts (``predict_one``, ``predict_proba_one``), works on batches
(``learn_many``, ``predict_many``, ``predict_proba_many`` on a pandas DataFrame or a 2-D numpy
array) and raises a change event (``drift_detected``) when significant contradicting data
arrive at a rate the current concept cannot explain.

river is not required. When it is installed the class is a ``river.base.MiniBatchClassifier``
(so ``river.evaluate``, pipelines, ``clone`` and river's estimator checks work); otherwise it
has the same methods on a small stand-in base.

Example::

    >>> from rapidadapt.stream import SignificanceNB
    >>> model = SignificanceNB()
    >>> for x, y in [({"colour": "red", "size": "s"}, True), ({"colour": "blue", "size": "l"}, False)] * 5:
    ...     model.learn_one(x, y)
    >>> model.predict_one({"colour": "red", "size": "s"})
    True
    >>> round(sum(model.predict_proba_one({"colour": "green"}).values()), 12)  # unseen value
    1.0
"""
from __future__ import annotations

import json
import zlib
from collections import deque
from typing import Any, Hashable, Iterable, Mapping

import numpy as np

from . import _core

__all__ = ["SignificanceNB"]

try:  # river is optional: with it the classifier is a river estimator
    from river import base as _river_base

    _Base: type = _river_base.MiniBatchClassifier
    _HAVE_RIVER = True
except ImportError:  # pragma: no cover - exercised only without river
    _HAVE_RIVER = False

    class _Base:  # type: ignore[no-redef]
        """Stand-in for river.base.MiniBatchClassifier: clone() and a parameter repr."""

        def _get_params(self) -> dict[str, Any]:
            import inspect

            return {name: getattr(self, name) for name in inspect.signature(type(self)).parameters}

        def clone(self, new_params: dict[str, Any] | None = None, include_attributes: bool = False):
            params = {**self._get_params(), **(new_params or {})}
            return type(self)(**params)

        def predict_one(self, x, **kwargs):
            proba = self.predict_proba_one(x, **kwargs)
            return max(proba, key=proba.get) if proba else None

        def __repr__(self) -> str:
            args = ", ".join(f"{k}={v!r}" for k, v in self._get_params().items())
            return f"{type(self).__name__}({args})"


_ABSENT = -1  # encoded state of a value the model cannot use (never learned for that feature)


def _is_missing(v: Any) -> bool:
    return v is None or (isinstance(v, float) and v != v)


def _rule_state(rule: Any) -> Any:
    """A keeping rule object as a picklable tuple (the rule bindings have no pickle support)."""
    if isinstance(rule, _core.SignificanceConfig):
        return ("__rule__", "SignificanceConfig", dict(theta=rule.theta, u=rule.u, criterion=rule.criterion,
                                                       liveness=rule.liveness, forget=rule.forget,
                                                       capacity=rule.capacity, estimator=rule.estimator))
    if isinstance(rule, _core.KeepAll):
        return ("__rule__", "KeepAll", dict(estimator=rule.estimator))
    if isinstance(rule, _core.Window):
        return ("__rule__", "Window", dict(n=rule.n, estimator=rule.estimator))
    if isinstance(rule, _core.Forgetting):
        return ("__rule__", "Forgetting", dict(decay=rule.decay, estimator=rule.estimator))
    return rule


def _rule_from_state(state: Any) -> Any:
    if isinstance(state, tuple) and len(state) == 3 and state[0] == "__rule__":
        kwargs = dict(state[2])
        if state[1] == "Window":
            return _core.Window(kwargs.pop("n"), **kwargs)
        if state[1] == "Forgetting":
            return _core.Forgetting(kwargs.pop("decay"), **kwargs)
        return getattr(_core, state[1])(**kwargs)
    return state


def _binomial_tail(k: int, n: int, p: float) -> float:
    """P[Binomial(n, p) >= k] = I_p(k, n - k + 1), evaluated by the core's degree of confidence:
    confidence([n - k + 1, k], u=p)[0] = I_p(k, n - k + 1) (design.md §4.1)."""
    if k <= 0:
        return 1.0
    if k > n:
        return 0.0
    if p > 0.5:  # the core's u is at most 0.5: P[X >= k] = 1 - P[n - X >= n - k + 1]
        return 1.0 - _binomial_tail(n - k + 1, n, 1.0 - p)
    return float(_core.confidence(np.array([n - k + 1.0, float(k)]), p)[0])


class SignificanceNB(_Base):
    """Naive Bayes over discrete features on the C++ evidence stores, with change events.

    The model is the thesis' policy learner (design.md §4.6) with the classes as behaviors and
    the features as sensors: a prior store over the classes and one evidence store over the
    classes per (feature, value), all with the same keeping rule. The class probabilities are
    P(c | x) ∝ P(c) Π_f P(x_f | c), with the rule's estimator on the kept counts (``mean``:
    Laplace, (1 + n) / (K + N)). Two further uses of the thesis' degree of confidence (the
    Dirichlet C of design.md §4.1, as ``Learner.confidence`` computes it for x, §4.12):
    ``keep_confidence`` skips the data the model is already sure of, and the change test below
    counts wrong predictions made with confidence ≥ ``contradiction_confidence``.

    Parameters
    ----------
    rule
        The keeping rule of every store: ``"keep_all"`` (default: every datum is counted),
        ``"significance"`` (the thesis' rule, from ``theta``, ``u``, ``criterion``,
        ``liveness``, ``forget`` and ``capacity``), ``"window"`` (the last ``window_size``
        data), ``"forgetting"`` (counts decay by ``decay``), or a ``rapidadapt`` rule object
        (``SignificanceConfig``, ``KeepAll``, ``Window``, ``Forgetting``), used as is. Why the
        default is not the thesis' rule: a store (f, v) over the classes sees the classes mixed at
        a stable ratio, which the significance rule turns into a nearly balanced count (the
        majority stops being kept once confident, the minority is kept by the liveness guard), so
        P(x_f | c) is biased; measured in bench/stream_results.md (design.md §4.13).
    theta, u, criterion, liveness, forget, capacity
        The significance rule (``rapidadapt.SignificanceConfig``, same meaning and validation),
        used when ``rule="significance"``. ``forget="none"`` by default here.
    window_size, decay
        Of ``rule="window"`` and ``rule="forgetting"``.
    estimator
        ``"mean"`` (Laplace) or ``"ml"`` (design.md §4.9), for the string rules.
    keep_confidence
        None (default): every datum goes to the stores. A number in (0, 1]: a datum whose class
        the model already predicts, with degree of confidence ≥ ``keep_confidence``, is not
        learned: it would hardly change the confidence (the thesis' idea applied to the whole
        classifier). This bounds the stores on a stable concept.
    detect_changes
        Raise change events and restart the model at them (default). False: never.
    contradiction_confidence
        A wrong prediction counts as a *contradiction* for the change test when the degree of
        confidence of the predicted class is at least this. 0 (default): every wrong prediction
        (measured better on SEA than 0.95, design.md §4.13).
    windows
        Lengths of the recent windows the change test looks at (a tuple of ints ≥ 2).
    delta
        The change test's level. After each contradiction, for every window length w: with k
        contradictions among the window's w data, and C among the N data learned since the
        last restart before the window (the reference, N ≥ max(w, ``min_reference``)), a change
        is declared when k ≥ ``min_contradictions``, k > w p0 and P[Binomial(w, p0) ≥ k] <
        ``delta``, with p0 = (C + 1) / (N + 2). The tail is I_p0(k, w − k + 1), the core's
        degree of confidence of a two-class Dirichlet (``rapidadapt.confidence``).
    min_contradictions
        The least number of contradictions in a window that can declare a change.
    min_reference
        The least number of data in the reference before a window is tested.
    warmup
        Data learned after a (re)start before contradictions are counted.

    Rules for what the model has not seen (no exception is raised for them)
    ------------------------------------------------------------------------
    - Classes and feature values are discovered online; a new one is added to the model (with
      empty stores, nothing kept changes) when it is first *learned*. Any hashable value is a
      category (1, 1.0 and True are the same category, as dict keys); ``None`` and float NaN mean
      "absent".
    - A feature missing from x (or absent) is learned, and predicted, as the value "absent" of
      that feature, a category like any other. A feature exists from the first datum that has
      it; the data before are not counted for it (its stores start empty).
    - At prediction, a feature never learned is ignored, and so is a value never learned for a
      feature: it contributes no evidence (likelihood 1 for every class: it is marginalised out).
    - Before anything is learned ``predict_proba_one`` returns ``{}`` and ``predict_one`` None;
      with one class learned, that class has probability 1.
    - A ``learn_one`` whose x has no feature while no feature is known only registers the class.
    Bad input raises: y None or NaN (``ValueError``), unhashable y, feature names or values
    (``TypeError``), x that is not a dict or 1-D array (``TypeError``/``ValueError``).

    Change events
    -------------
    ``drift_detected`` is True right after the ``learn_one`` that declared a change (as river's
    detectors after ``update``). At a change the model restarts: a fresh learner (same classes
    and values) replays the data since the first contradiction of the window that declared it,
    so the new concept's first data are not lost. ``changes`` lists the data counts (1-based
    index of the datum) at which changes were declared.

    Cost: ``learn_one`` is one C++ observation (plus one C++ degree of confidence when
    ``keep_confidence`` or ``contradiction_confidence`` need it); ``predict_one`` one C++
    posterior, which the ``learn_one`` of the same x right after reuses (the prequential
    pattern). A new class or value rebuilds the learner once (O(model size)). ``learn_many`` is
    exactly ``learn_one`` row by row; ``predict_many`` is one C++ batch posterior.
    """

    _mutable_attributes: set[str] = set()

    def __init__(self, rule: Any = "keep_all", theta: float = 1e-6, u: float = 0.5,
                 criterion: str = "decision", liveness: bool = True, forget: str = "none",
                 capacity: int = 0, window_size: int = 100, decay: float = 0.99, estimator: str = "mean",
                 keep_confidence: float | None = None, detect_changes: bool = True,
                 contradiction_confidence: float = 0.0, windows: tuple = (30, 300, 1000), delta: float = 1e-4,
                 min_contradictions: int = 3, min_reference: int = 300, warmup: int = 30):
        self.rule = rule
        self.theta = theta
        self.u = u
        self.criterion = criterion
        self.liveness = liveness
        self.forget = forget
        self.capacity = capacity
        self.window_size = window_size
        self.decay = decay
        self.estimator = estimator
        self.keep_confidence = keep_confidence
        self.detect_changes = detect_changes
        self.contradiction_confidence = contradiction_confidence
        self.windows = windows
        self.delta = delta
        self.min_contradictions = min_contradictions
        self.min_reference = min_reference
        self.warmup = warmup

        rules = (_core.SignificanceConfig, _core.KeepAll, _core.Window, _core.Forgetting)
        if isinstance(rule, rules):
            self._rule = rule
        elif rule == "keep_all":
            self._rule = _core.KeepAll(estimator=estimator)
        elif rule == "significance":
            self._rule = _core.SignificanceConfig(theta=theta, u=u, criterion=criterion, liveness=liveness,
                                                  forget=forget, capacity=capacity, estimator=estimator)
        elif rule == "window":
            self._rule = _core.Window(window_size, estimator=estimator)
        elif rule == "forgetting":
            self._rule = _core.Forgetting(decay, estimator=estimator)
        else:
            raise ValueError("rule must be 'keep_all', 'significance', 'window', 'forgetting' or a rapidadapt "
                             f"keeping rule, got {rule!r}")
        if not isinstance(detect_changes, bool):
            raise TypeError(f"detect_changes must be a bool, got {detect_changes!r}")
        if keep_confidence is not None and not 0.0 < keep_confidence <= 1.0:
            raise ValueError(f"keep_confidence must be None or in (0, 1], got {keep_confidence}")
        if not 0.0 <= contradiction_confidence <= 1.0:
            raise ValueError(f"contradiction_confidence must be in [0, 1], got {contradiction_confidence}")
        ws = tuple(windows) if isinstance(windows, (tuple, list)) else ()
        if not ws or any(not isinstance(w, (int, np.integer)) or isinstance(w, bool) or w < 2 for w in ws):
            raise ValueError(f"windows must be a non-empty tuple of ints >= 2, got {windows!r}")
        self._windows = tuple(sorted(int(w) for w in ws))
        if not 0.0 < delta < 1.0:
            raise ValueError(f"delta must be in (0, 1), got {delta}")
        for name in ("min_contradictions", "min_reference", "warmup"):
            v = getattr(self, name)
            if not isinstance(v, (int, np.integer)) or isinstance(v, bool) or v < (1 if name == "min_contradictions" else 0):
                raise ValueError(f"{name} must be an int >= {1 if name == 'min_contradictions' else 0}, got {v!r}")

        self._classes: list[Hashable] = []
        self._class_index: dict[Hashable, int] = {}
        self._features: list[Hashable] = []
        self._feature_index: dict[Hashable, int] = {}
        self._values: list[dict[Hashable, int]] = []   # per feature: value -> state
        self._absent: list[int] = []                    # per feature: state of "absent", or _ABSENT
        self._learner: _core.PolicyLearner | None = None
        self._version = 0                               # bumped whenever the model changes
        self._cache: tuple | None = None                # (version, states tuple, posterior list)
        self._n = 0                                     # data learned
        self._skipped = 0                               # data not learned (keep_confidence)
        self._flags: list[int] = [0]                    # prefix sums of contradictions since the start
        self._recent: deque = deque(maxlen=self._windows[-1])  # (states, class) of the newest data
        self._eval_from = self.warmup                   # data since the start before contradictions count
        self._fired = 0                                 # window that declared the last change
        self._dirty = False                             # classes/values added, learner not yet grown
        self._drift = False
        self._changes: list[int] = []

    # ----------------------------------------------------------------- pickling (copy, deepcopy)
    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        state["rule"] = _rule_state(state["rule"])
        state["_rule"] = _rule_state(state["_rule"])
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        state = dict(state)
        state["rule"] = _rule_from_state(state["rule"])
        state["_rule"] = _rule_from_state(state["_rule"])
        self.__dict__.update(state)

    # ----------------------------------------------------------------- river's metadata
    @property
    def _multiclass(self) -> bool:
        return True

    @classmethod
    def _unit_test_params(cls):
        yield {}
        yield {"detect_changes": False}

    def _unit_test_skips(self) -> set[str]:
        # Every distinct float is a category here; river's check datasets are continuous, so the
        # number of (feature, value) stores grows with the stream by design.
        return {"check_bounded_memory_growth"}

    # ----------------------------------------------------------------- public state
    @property
    def drift_detected(self) -> bool:
        """True when the last ``learn_one`` declared a change (and restarted the model)."""
        return self._drift

    @property
    def changes(self) -> list[int]:
        """Data counts (1-based) at which changes were declared."""
        return list(self._changes)

    @property
    def n_learned(self) -> int:
        """Data learned so far."""
        return self._n

    @property
    def classes(self) -> list[Hashable]:
        """The classes learned, in order of first appearance."""
        return list(self._classes)

    @property
    def features(self) -> list[Hashable]:
        """The features learned, in order of first appearance."""
        return list(self._features)

    @property
    def learner(self) -> _core.PolicyLearner | None:
        """The C++ learner (classes = behaviors in ``classes`` order, features = sensors; state d
        of sensor i is the d-th value learned for feature i). None before the first datum."""
        return self._learner

    @property
    def keeping_rule(self) -> Any:
        """The keeping rule of every store."""
        return self._rule

    def values(self, feature: Hashable) -> list[Hashable]:
        """The values learned for ``feature``, in state order (None stands for "absent")."""
        return list(self._values[self._feature_index[feature]])

    # ----------------------------------------------------------------- encoding
    def _items(self, x: Any) -> Iterable[tuple[Hashable, Any]]:
        if isinstance(x, Mapping):
            return x.items()
        if isinstance(x, np.ndarray):
            if x.ndim != 1:
                raise ValueError(f"x must be a dict or a 1-D array, got an array of shape {x.shape}")
            return enumerate(x.tolist())
        if isinstance(x, (list, tuple)):
            return enumerate(x)
        raise TypeError(f"x must be a dict (feature -> value) or a 1-D array, got {type(x).__name__}")

    def _encode_predict(self, x: Any) -> list[int]:
        """States of x for the current model; _ABSENT where the model has nothing to say."""
        if type(x) is dict and len(x) == len(self._features):  # fast path: every feature, known values
            fi, vals, states = self._feature_index, self._values, list(self._absent)
            try:
                for key, v in x.items():
                    i = fi[key]
                    states[i] = vals[i][v]
                return states
            except (KeyError, TypeError):
                pass
        states = list(self._absent)
        for key, v in self._items(x):
            i = self._feature_index.get(key)
            if i is None:
                continue
            if _is_missing(v):
                continue
            try:
                d = self._values[i].get(v)
            except TypeError:
                raise TypeError(f"value of feature {key!r} is not hashable: {v!r}") from None
            states[i] = _ABSENT if d is None else d
        return states

    def _encode_learn(self, x: Any) -> list[int] | None:
        """States of x, adding its new features and values to the model first."""
        if type(x) is dict and len(x) == len(self._features) and self._features:  # fast path
            fi, vals, states = self._feature_index, self._values, list(self._absent)
            try:
                for key, v in x.items():
                    i = fi[key]
                    states[i] = vals[i][v]
                return states
            except (KeyError, TypeError):
                pass
        items = list(self._items(x))
        new_features: list[Hashable] = []
        for key, v in items:
            try:
                hash(key)
                if not _is_missing(v):
                    hash(v)
            except TypeError:
                raise TypeError(f"feature names and values must be hashable, got {key!r}: {v!r}") from None
            if key not in self._feature_index and key not in new_features:
                new_features.append(key)
        for key in new_features:
            self._add_feature(key)
        present = set()
        states = [0] * len(self._features)
        for key, v in items:
            i = self._feature_index[key]
            present.add(i)
            value = None if _is_missing(v) else v
            d = self._values[i].get(value)
            if d is None:
                d = self._add_value(i, value)
            states[i] = d
        for i in range(len(self._features)):
            if i not in present:
                d = self._values[i].get(None)
                states[i] = self._add_value(i, None) if d is None else d
        if not self._features:
            return None
        self._sync()
        return states

    # ----------------------------------------------------------------- growth
    def _add_feature(self, key: Hashable) -> None:
        self._feature_index[key] = len(self._features)
        self._features.append(key)
        self._values.append({})
        self._absent.append(_ABSENT)
        self._dirty = True

    def _add_value(self, i: int, value: Hashable) -> int:
        d = len(self._values[i])
        self._values[i][value] = d
        if value is None:
            self._absent[i] = d
        self._dirty = True
        return d

    def _add_class(self, y: Hashable) -> int:
        c = len(self._classes)
        self._class_index[y] = c
        self._classes.append(y)
        self._dirty = True
        return c

    def _sizes(self) -> tuple[int, list[int]]:
        return max(2, len(self._classes)), [max(2, len(v)) for v in self._values]

    def _fresh_learner(self) -> _core.PolicyLearner:
        m, cards = self._sizes()
        return _core.PolicyLearner(m, cards, self._rule)

    def _sync(self) -> None:
        """Make the C++ learner's sizes match the classes and values known (exact growth: the new
        class or value has empty stores; nothing already kept changes)."""
        if not self._dirty:
            return
        self._dirty = False
        m, cards = self._sizes()
        learner = self._learner
        if learner is None:
            if self._features:
                self._learner = self._fresh_learner()
                self._version += 1
            return
        old_cards = list(learner.sensor_states)
        if learner.behaviors == m and old_cards == cards:
            return
        head, body = learner.__getstate__().split(b"\n", 1)
        payload = json.loads(body)
        m_old = payload["behaviors"]
        pad = [0.0] * (m - m_old)

        def grown(store: dict) -> dict:
            store["counts"] = list(store["counts"]) + pad
            return store

        def empty() -> dict:
            return {"counts": [0.0] * m, "data": [], "offers": 0}

        payload["prior_store"] = grown(payload["prior_store"])
        stores = [grown(s) for s in payload["stores"]]
        new_stores: list[dict] = []
        at = 0
        for i, card in enumerate(cards):
            old = old_cards[i] if i < len(old_cards) else 0
            new_stores.extend(stores[at:at + old])
            at += old
            new_stores.extend(empty() for _ in range(card - old))
        payload["behaviors"] = m
        payload["sensor_states"] = cards
        payload["stores"] = new_stores
        text = json.dumps(payload, separators=(",", ":")).encode()
        kind = head.split()[2].decode()
        state = f"rapidadapt-model 1 {kind} {len(text)} {zlib.crc32(text):08x}\n".encode() + text
        rebuilt = _core.PolicyLearner.__new__(_core.PolicyLearner)
        rebuilt.__setstate__(state)
        self._learner = rebuilt
        self._version += 1

    # ----------------------------------------------------------------- inference
    def _posterior(self, states: list[int]) -> list[float]:
        """P(c | x) over the learner's behaviors (m >= 2 entries, class order)."""
        learner = self._learner
        key = tuple(states)
        cache = self._cache
        if cache is not None and cache[0] == self._version and cache[1] == key:
            return cache[2]
        if _ABSENT not in states:
            post = learner.posterior(states).tolist()
        else:
            lambdas = []
            any_known = False
            for i, d in enumerate(states):
                card = learner.sensor_states[i]
                lam = np.ones(card)
                if d != _ABSENT:
                    lam = np.zeros(card)
                    lam[d] = 1.0
                    any_known = True
                lambdas.append(lam)
            post = (learner.posterior_soft(lambdas) if any_known else learner.prior()).tolist()
        self._cache = (self._version, key, post)
        return post

    def _argmax(self, post: list[float]) -> int:
        k = len(self._classes)
        top = post[:k]
        return top.index(max(top))

    def _proba(self, post: list[float]) -> dict[Hashable, float]:
        if len(self._classes) == 1:
            return {self._classes[0]: 1.0}
        return dict(zip(self._classes, post))

    def predict_proba_one(self, x: Any, **kwargs: Any) -> dict[Hashable, float]:
        """P(c | x) for every class learned (sums to 1); ``{}`` before any class is learned."""
        if not self._classes:
            return {}
        if self._learner is None:
            return {c: 1.0 / len(self._classes) for c in self._classes} if len(self._classes) > 1 \
                else {self._classes[0]: 1.0}
        return self._proba(self._posterior(self._encode_predict(x)))

    def predict_one(self, x: Any, **kwargs: Any) -> Hashable | None:
        """The most probable class (the first learned among ties); None before any class."""
        if not self._classes:
            return None
        if self._learner is None or len(self._classes) == 1:
            return self._classes[0]
        return self._classes[self._argmax(self._posterior(self._encode_predict(x)))]

    # ----------------------------------------------------------------- learning
    def learn_one(self, x: Any, y: Hashable, **kwargs: Any) -> None:
        """Learn one datum: features ``x`` (dict or 1-D array), class ``y`` (hashable, not None)."""
        if y is None or (isinstance(y, float) and y != y):
            raise ValueError("y must be a class label, got a missing value")
        try:
            c = self._class_index.get(y)
        except TypeError:
            raise TypeError(f"y must be hashable, got {type(y).__name__}") from None
        states = self._encode_learn(x)  # validates x before anything is learned
        if c is None:
            c = self._add_class(y)
            self._sync()
        self._drift = False
        if states is None:
            return
        self._learn_states(states, c)

    def _learn_states(self, states: list[int], c: int) -> None:
        learner = self._learner
        contradiction = 0
        skip = False
        two = len(self._classes) > 1
        detect = self.detect_changes and two and len(self._flags) - 1 >= self._eval_from
        if detect or (self.keep_confidence is not None and two):
            predicted = self._argmax(self._posterior(states))
            if predicted != c:
                if detect and (self.contradiction_confidence <= 0.0
                               or learner.confidence(states) >= self.contradiction_confidence):
                    contradiction = 1
            elif self.keep_confidence is not None and learner.confidence(states) >= self.keep_confidence:
                skip = True
        if skip:
            self._skipped += 1
        else:
            learner.observe(states, c)
            self._version += 1
        self._n += 1
        self._flags.append(self._flags[-1] + contradiction)
        self._recent.append((states, c))
        if contradiction and self._test():
            self._restart()

    def _test(self) -> bool:
        """The change test (see the class docstring); runs after a significant contradiction."""
        flags = self._flags
        t = len(flags) - 1
        ref = self._eval_from
        for w in self._windows:
            n_old = t - w - ref  # the reference: evaluated data before the window
            if n_old < max(w, self.min_reference):
                continue
            k = flags[t] - flags[t - w]
            if k < self.min_contradictions:
                continue
            p0 = (flags[t - w] - flags[ref] + 1.0) / (n_old + 2.0)
            if k <= w * p0:
                continue
            if _binomial_tail(k, w, p0) < self.delta:
                self._fired = w
                return True
        return False

    def _restart(self) -> None:
        w = self._fired
        flags = self._flags
        t = len(flags) - 1
        first = next(j for j in range(t - w + 1, t + 1) if flags[j] > flags[j - 1])  # 1-based datum
        replay = list(self._recent)[-(t - first + 1):]
        self._learner = self._fresh_learner()
        self._version += 1
        self._changes.append(self._n)
        self._drift = True
        self._flags = [0]
        keep = deque(maxlen=self._windows[-1])
        for states, c in replay:
            self._learner.observe(states, c)
            self._flags.append(0)
            keep.append((states, c))
        self._recent = keep
        self._eval_from = max(self.warmup, len(replay))

    # ----------------------------------------------------------------- batches
    def _rows(self, X: Any) -> tuple[list[Hashable] | None, list[list[Any]]]:
        try:
            import pandas as pd
        except ImportError:  # pragma: no cover
            pd = None
        if pd is not None and isinstance(X, pd.DataFrame):
            return list(X.columns), X.astype(object).values.tolist()
        arr = np.asarray(X, dtype=object)
        if arr.ndim != 2:
            raise ValueError(f"X must be a DataFrame or a 2-D array, got shape {arr.shape}")
        return None, arr.tolist()

    def learn_many(self, X: Any, y: Any, **kwargs: Any) -> None:
        """Learn the rows of X (a DataFrame: columns are features; a 2-D array: column j is
        feature j) with classes y in order: exactly ``learn_one`` row by row, on the row's dict
        without its missing (None/NaN) entries."""
        columns, rows = self._rows(X)
        labels = list(y.tolist() if hasattr(y, "tolist") else y)
        if len(labels) != len(rows):
            raise ValueError(f"X has {len(rows)} rows but y has {len(labels)} labels")
        names = columns if columns is not None else range(len(rows[0]) if rows else 0)
        for j, row in enumerate(rows):
            self.learn_one({k: v for k, v in zip(names, row) if not _is_missing(v)}, labels[j])

    def predict_proba_many(self, X: Any):
        """A DataFrame (one column per class, in ``classes`` order) of ``predict_proba_one``."""
        import pandas as pd

        columns, rows = self._rows(X)
        index = X.index if isinstance(X, pd.DataFrame) else None
        if not self._classes:
            return pd.DataFrame(index=index if index is not None else range(len(rows)))
        out = np.empty((len(rows), len(self._classes)))
        post = self._posterior_rows(columns, rows)
        if len(self._classes) == 1:
            out[:] = 1.0
        else:
            out[:] = post[:, : len(self._classes)]
        return pd.DataFrame(out, columns=list(self._classes), index=index)

    def predict_many(self, X: Any):
        """A Series (numpy input: an object array) of ``predict_one`` for every row of X."""
        import pandas as pd

        columns, rows = self._rows(X)
        if not self._classes:
            labels: list = [None] * len(rows)
        elif self._learner is None or len(self._classes) == 1:
            labels = [self._classes[0]] * len(rows)
        else:
            post = self._posterior_rows(columns, rows)
            labels = [self._classes[i] for i in np.argmax(post[:, : len(self._classes)], axis=1).tolist()]
        if isinstance(X, pd.DataFrame):
            return pd.Series(labels, index=X.index, dtype=object)
        return np.array(labels, dtype=object)

    def _posterior_rows(self, columns, rows) -> np.ndarray:
        learner = self._learner
        if learner is None:
            k = max(2, len(self._classes))
            return np.full((len(rows), k), 1.0 / max(1, len(self._classes)))
        encoded = [self._encode_predict(dict(zip(columns, r)) if columns is not None else dict(enumerate(r)))
                   for r in rows]
        states = np.array(encoded, dtype=np.int32).reshape(len(rows), len(self._features))
        full = (states != _ABSENT).all(axis=1)
        out = np.empty((len(rows), learner.behaviors))
        if full.any():
            out[full] = learner.posterior_batch(states[full])
        for j in np.flatnonzero(~full).tolist():
            out[j] = self._posterior(encoded[j])
        return out
