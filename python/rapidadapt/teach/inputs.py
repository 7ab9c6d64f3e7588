"""The person's input, independent of pygame: held keys and a thresholded stick -> the behavior of
the tick (or None), and the input-to-tick latency (from an input event to the tick that uses it)."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

FORWARD, LEFT, RIGHT = 0, 1, 2
STICK_THRESHOLD = 0.5  # the thesis' "predetermined threshold" (4.4): half deflection


def stick_behavior(x: float, y: float, threshold: float = STICK_THRESHOLD) -> int | None:
    """A stick position (x right, y down, each in [-1, 1], pygame's convention) as a behavior:
    sideways past the threshold turns (the larger deflection wins), pushed forward past it drives
    forward; inside the threshold, or pulled back, there is no input."""
    if abs(x) >= threshold and abs(x) >= abs(y):
        return LEFT if x < 0 else RIGHT
    if -y >= threshold:
        return FORWARD
    return None


@dataclass
class InputState:
    """What is held now. Keys: the most recently pressed key still held wins; without a key, the
    hat (d-pad), then the stick. behaviors: how many the learner has (others are ignored)."""
    behaviors: int = 3
    threshold: float = STICK_THRESHOLD
    _keys: dict = field(default_factory=dict)   # key code -> behavior, in press order
    _stick: int | None = None
    _hat: int | None = None

    def _allowed(self, b: int | None) -> int | None:
        return b if b is not None and 0 <= b < self.behaviors else None

    def current(self) -> int | None:
        if self._keys:
            return next(reversed(self._keys.values()))
        return self._hat if self._hat is not None else self._stick

    def press(self, key: int, behavior: int) -> bool:
        """A key that means `behavior` went down; True if the tick's behavior changed."""
        before = self.current()
        if self._allowed(behavior) is None:
            return False
        self._keys.pop(key, None)
        self._keys[key] = behavior
        return self.current() != before

    def release(self, key: int) -> bool:
        before = self.current()
        self._keys.pop(key, None)
        return self.current() != before

    def stick(self, x: float, y: float) -> bool:
        before = self.current()
        self._stick = self._allowed(stick_behavior(x, y, self.threshold))
        return self.current() != before

    def hat(self, x: int, y: int) -> bool:
        """A d-pad (x right, y up): up forward, left/right turn."""
        before = self.current()
        self._hat = self._allowed(LEFT if x < 0 else RIGHT if x > 0 else FORWARD if y > 0 else None)
        return self.current() != before

    def clear(self) -> None:
        self._keys.clear()
        self._stick = self._hat = None


@dataclass
class LatencyMeter:
    """Input-to-tick latency: an input event at time e is used by the first tick starting at s >= e;
    its latency is s - e (seconds, one clock for both)."""
    pending: list = field(default_factory=list)
    samples: list = field(default_factory=list)

    def event(self, t: float) -> None:
        self.pending.append(t)

    def tick(self, start: float) -> None:
        for t in self.pending:
            self.samples.append(max(0.0, start - t))
        self.pending.clear()

    def drop_pending(self) -> None:
        """Events while paused are not used by a tick on time: not measured."""
        self.pending.clear()

    def stats(self, period: float) -> dict:
        if not self.samples:
            return {"events": 0}
        a = np.asarray(self.samples)
        p50, p99 = (float(np.quantile(a, q)) for q in (0.5, 0.99))
        return {"events": int(a.size), "p50_ms": p50 * 1e3, "p99_ms": p99 * 1e3, "max_ms": float(a.max()) * 1e3,
                "p50_periods": p50 / period, "p99_periods": p99 / period}
