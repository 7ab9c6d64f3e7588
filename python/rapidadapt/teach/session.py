"""A teaching session without a window: the person's input as the teacher of the real ControlLoop,
its recording (inputs.csv) and the files a session writes.

The person is a Teacher subclass (HumanTeacher) whose decide() returns the behavior held now, or
None when nothing is held: no input means no demonstration, and the loop acts on argmax Bel. Each
tick is one ControlLoop.run_ticks(1), so a session is the same tick the embedded executable runs.
What a session records per tick (inputs.csv) is all it needs to run again: the same scenario, the
same starting learner and the same inputs give the same log, byte for byte.

With the scenario's `ask` field (`rapidadapt teach SCENARIO --ask [GATE]`) the robot asks for help
(design.md §4.12): before each tick its AskRule decides whether it asks and why, and the log gains
`asked` and `ask_reason`. The person answers by holding a key, or not; nothing is forced. The
rule's state is saved beside the learner's checkpoint (`learner.ask.json`), so a resumed session
asks as the saved one would have."""
from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from .. import _core as core
from ..experiments import runs

NO_INPUT = -1
INPUTS_HEADER = ("time", "behavior", "restart")
ASK_STATE_SUFFIX = ".ask.json"  # the ask rule's state, beside a checkpoint: learner.ckpt -> learner.ask.json


class HumanTeacher(core.Teacher):
    """The person at the keyboard or joystick: demonstrates `held` (a behavior index, or None)."""

    def __init__(self) -> None:
        super().__init__(0)
        self.held: int | None = None

    def decide(self, t: float, world: core.World) -> int | None:  # noqa: ARG002 - the loop's signature
        """The behavior held now (None: no input, the robot drives itself)."""
        return self.held


@dataclass(frozen=True)
class InputRow:
    time: float      # the tick's simulated time (the log's `time`)
    behavior: int    # the behavior held during the tick, -1 for no input
    restart: bool    # the episode was restarted (R) just before this tick


def write_inputs(rows: Sequence[InputRow], path: Any) -> None:
    """inputs.csv: `time,behavior,restart`, one row per tick. Times are written exactly (repr)."""
    with open(path, "w", newline="") as f:
        f.write(",".join(INPUTS_HEADER) + "\n")
        for r in rows:
            f.write(f"{r.time!r},{r.behavior},{int(r.restart)}\n")


def read_inputs(path: Any, behaviors: int | None = None) -> list[InputRow]:
    """Reads inputs.csv (the `restart` column is optional: a scripted `time,behavior` file works).
    Raises ValueError naming the line that is wrong."""
    path = Path(path)
    if path.exists() and not path.is_file():  # stat only: reading a FIFO would block
        raise ValueError(f"--replay {path}: not a regular file (a FIFO, a device or a folder cannot be replayed)")
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ValueError(f"--replay {path}: no such file") from None
    except OSError as e:
        raise ValueError(f"--replay {path}: cannot read it ({e.strerror})") from None
    lines = list(csv.reader(text.splitlines()))
    if not lines or [c.strip() for c in lines[0]] not in (list(INPUTS_HEADER), list(INPUTS_HEADER[:2])):
        raise ValueError(f"--replay {path}: the first line must be 'time,behavior' or 'time,behavior,restart'")
    width = len(lines[0])
    out: list[InputRow] = []
    for number, cells in enumerate(lines[1:], start=2):
        if not cells:
            continue
        where = f"--replay {path}, line {number}"
        if len(cells) != width:
            raise ValueError(f"{where}: {len(cells)} fields, expected {width}")
        try:
            t = float(cells[0])
            b = int(cells[1])
            restart = int(cells[2]) if width == 3 else 0
        except ValueError:
            raise ValueError(f"{where}: '{','.join(cells)}' is not a number, an integer behavior"
                             f"{' and 0/1' if width == 3 else ''}") from None
        if not math.isfinite(t):
            raise ValueError(f"{where}: time {cells[0]} is not finite")
        if b < NO_INPUT or (behaviors is not None and b >= behaviors):
            allowed = f"-1 (no input) or 0..{behaviors - 1}" if behaviors is not None else "-1 or a behavior >= 0"
            raise ValueError(f"{where}: behavior {b} is not allowed: allowed are {allowed}")
        if restart not in (0, 1):
            raise ValueError(f"{where}: restart {restart} is not allowed: allowed are 0 and 1")
        out.append(InputRow(t, b, bool(restart)))
    return out


def rule_to_spec(rule: Any) -> dict[str, Any]:
    """A learner's keeping rule object as scenario JSON (the inverse of the scenario's rule field)."""
    if isinstance(rule, core.SignificanceConfig):
        return {"kind": "significance", "theta": rule.theta, "u": rule.u, "criterion": rule.criterion,
                "liveness": rule.liveness, "forget": rule.forget, "capacity": rule.capacity,
                "estimator": rule.estimator}
    if isinstance(rule, core.KeepAll):
        return {"kind": "keep_all", "estimator": rule.estimator}
    if isinstance(rule, core.Window):
        return {"kind": "window", "n": rule.n, "estimator": rule.estimator}
    if isinstance(rule, core.Forgetting):
        return {"kind": "forgetting", "decay": rule.decay, "estimator": rule.estimator}
    raise ValueError(f"unknown keeping rule {rule!r}")


def learner_kind(learner: Any) -> str:
    """The learner's kind as a scenario names it: "preference", "policy" or "state"."""
    return str(learner.kind)  # the learner contract's kind: "preference", "policy" or "state"


def load_resumed(path: Any, spec: Mapping[str, Any]) -> tuple[Any, dict[str, Any]]:
    """The learner saved in the checkpoint `path`, and the scenario with the checkpoint's keeping
    rule (the learner keeps its own). A learner that does not fit the scenario is a ValueError."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"--resume {path}: no such file")
    try:
        learner = core.load_model(str(path))
    except core.CheckpointError as e:
        raise ValueError(f"--resume {path}: {e}") from None
    wanted = spec["learner"]["kind"]
    if learner_kind(learner) != wanted:
        raise ValueError(f"--resume {path}: it holds a {learner_kind(learner)} learner, but scenario "
                         f"'{spec.get('name', '')}' has a {wanted} learner")
    m = int(spec["learner"]["behaviors"])
    if learner.behaviors != m:
        raise ValueError(f"--resume {path}: its learner has {learner.behaviors} behaviors, the scenario's {m}")
    out = json.loads(json.dumps(spec))
    out["learner"]["rule"] = rule_to_spec(learner.rule)
    return learner, out


def ask_state_path(checkpoint: Any) -> Path:
    """Where the ask rule's state of a session saved as `checkpoint` is: learner.ckpt -> learner.ask.json."""
    checkpoint = Path(checkpoint)
    return checkpoint.with_name(checkpoint.stem + ASK_STATE_SUFFIX)


def load_ask_state(checkpoint: Any) -> str | None:
    """The ask rule state saved beside `checkpoint` (None: there is none, the rule starts afresh).
    Checked when the rule restores it; an unreadable file is a ValueError naming it."""
    path = ask_state_path(checkpoint)
    if not path.exists():
        return None
    try:
        return path.read_text()
    except (OSError, UnicodeDecodeError) as e:
        raise ValueError(f"--resume {checkpoint}: cannot read the ask rule's state {path.name} ({e})") from None


def stored_of(learner: Any) -> float:
    """Data kept by the learner's stores now."""
    return float(learner.stored)


@dataclass
class Session:
    """One teaching session: the scenario's world and learner (or a resumed learner), the person
    as teacher, and the loop. tick(behavior) runs one tick with that input."""
    spec: dict[str, Any]
    learner: Any = None
    max_ticks: int | None = None
    ask_state: str | None = None  # an AskRule.state_json() to start from (a resumed session)
    scenario: Any = field(init=False)
    world: Any = field(init=False)
    teacher: HumanTeacher = field(init=False)
    loop: Any = field(init=False)
    ask_rule: Any = field(init=False, default=None)
    rows: list = field(init=False, default_factory=list)
    inputs: list = field(init=False, default_factory=list)
    stored: list = field(init=False, default_factory=list)
    restarts: int = field(init=False, default=0)
    _restart_pending: bool = field(init=False, default=False)

    def __post_init__(self) -> None:
        self.scenario = core.Scenario.from_json(json.dumps({**self.spec, "duration_s": 0.0}),
                                                str(self.spec.get("name", "<spec>")))
        if self.learner is None:
            self.learner = self.scenario.learner
        self.world = self.scenario.world
        self.teacher = HumanTeacher()
        self.loop = core.ControlLoop(self.world, self.learner, self.teacher, rate_hz=float(self.spec["rate_hz"]))
        if self.spec.get("ask") is None and self.spec.get("teacher", {}).get("answers") == "asked":
            self.spec = {**self.spec, "ask": {}}  # a teacher who answers when asked implies a rule (defaults)
        if self.spec.get("ask") is not None:
            self.ask_rule = core.AskRule(core.AskConfig(**self.spec["ask"]), self.learner)
            if self.ask_state is not None:
                try:
                    self.ask_rule.restore_state(self.ask_state)
                except ValueError as e:
                    raise ValueError(f"the saved ask rule state does not fit: {e}") from None
            self.loop.set_ask_rule(self.ask_rule)
        elif self.ask_state is not None:
            raise ValueError("an ask rule state was given but the scenario does not ask: add --ask")
        if self.max_ticks is None:
            self.max_ticks = int(round(float(self.spec["duration_s"]) * float(self.spec["rate_hz"])))

    @property
    def behaviors(self) -> int:
        """m, the learner's number of behaviors (inputs 0..m-1 are allowed)."""
        return int(self.learner.behaviors)

    @property
    def ticks(self) -> int:
        """Ticks run so far."""
        return len(self.rows)

    @property
    def period(self) -> float:
        """Seconds per tick, 1 / rate_hz."""
        return float(self.loop.period)

    @property
    def done(self) -> bool:
        """True once max_ticks ticks have run (the scenario's duration)."""
        return self.ticks >= int(self.max_ticks or 0)

    def restart(self) -> None:
        """R: back to the start pose before the next tick (recorded in inputs.csv)."""
        self._restart_pending = True

    def tick(self, behavior: int | None) -> dict[str, np.ndarray]:
        """One tick of the real loop with `behavior` held (None: no input). Returns its log row."""
        if behavior is not None and not 0 <= behavior < self.behaviors:
            raise ValueError(f"behavior {behavior} is not allowed: the learner has {self.behaviors} behaviors")
        restart = self._restart_pending
        if restart:
            self.world.restart()
            self.restarts += 1
            self._restart_pending = False
        t = float(self.world.time)
        self.teacher.held = behavior
        row = self.loop.run_ticks(1)
        self.rows.append(row)
        self.inputs.append(InputRow(t, NO_INPUT if behavior is None else int(behavior), restart))
        self.stored.append(stored_of(self.learner))
        return row

    def replay(self, inputs: Iterable[InputRow], source: str = "inputs.csv") -> None:
        """Runs the recorded inputs (up to max_ticks), checking that every tick's time is the recorded one."""
        for k, r in enumerate(inputs):
            if self.done:
                break
            if r.restart:
                self.restart()
            self.tick(None if r.behavior == NO_INPUT else r.behavior)
            t = self.inputs[-1].time
            if t != r.time:
                raise ValueError(f"--replay {source}: row {k + 1} is at time {r.time!r} but the session's tick "
                                 f"{k + 1} is at {t!r}: it was recorded with another scenario or --rate")

    def log(self) -> dict[str, np.ndarray]:
        """Every tick so far as one log: a dict of numpy arrays, one row per tick (ControlLoop.run_ticks' fields)."""
        if not self.rows:
            return self.loop.run_ticks(0)
        return {key: np.concatenate([r[key] for r in self.rows]) for key in self.rows[0]}

    def result(self) -> runs.RunResult:
        """The session as a run's result (no switches: a person has no schedule)."""
        spec = {**self.spec, "duration_s": self.ticks / float(self.spec["rate_hz"])}
        return runs.RunResult(spec, self.log(), np.asarray(self.stored, dtype=float), None, [], self.learner)


def summary(session: Session, source: str, extra: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The run's summary (run_command.summary_of) plus what only a session has."""
    from ..commands.run_command import summary_of

    result = session.result()
    out = summary_of(result, source)
    out.pop("switches", None)
    behaviors = np.asarray([r.behavior for r in session.inputs], dtype=int)
    action = np.asarray(result.log["action"], dtype=int) if session.ticks else np.zeros(0, int)
    out["teach"] = {
        "input_ticks": int(np.count_nonzero(behaviors >= 0)),
        "robot_ticks": int(np.count_nonzero(behaviors < 0)),
        "restarts": session.restarts,
        "taught": {runs.behavior_name(b): int(np.count_nonzero(behaviors == b)) for b in range(session.behaviors)},
        "robot_actions": {runs.behavior_name(b): int(np.count_nonzero((behaviors < 0) & (action == b)))
                          for b in range(session.behaviors)},
    }
    if session.ask_rule is not None:
        out["teach"]["asking"] = asking_summary(result.log, behaviors, session.period, session.spec["ask"])
    if extra:
        out["teach"].update(extra)
    return out


ANSWER_WINDOW_S = 1.0  # a request counts as answered when a key is held during it or this long after


def requests_of(asked: np.ndarray) -> list[tuple[int, int]]:
    """The requests of an `asked` column: (first tick, last tick + 1) of each run of asking ticks."""
    a = np.concatenate([[False], np.asarray(asked, dtype=bool), [False]])
    edges = np.flatnonzero(a[1:] != a[:-1])
    return list(zip(edges[0::2].tolist(), edges[1::2].tolist()))


def asking_summary(log: Mapping[str, np.ndarray], behaviors: np.ndarray, period: float,
                   ask: Mapping[str, Any]) -> dict[str, Any]:
    """How often the robot asked and how often the person answered: requests (runs of asking
    ticks), asking ticks by reason, and the requests answered (a key held during the request or
    within ANSWER_WINDOW_S after its last tick)."""
    asked = np.asarray(log["asked"], dtype=bool)
    reason = np.asarray(log["ask_reason"], dtype=int)
    held = np.asarray(behaviors) >= 0
    after = int(round(ANSWER_WINDOW_S / period))
    spans = requests_of(asked)
    answered = sum(bool(held[b:min(len(held), e + after)].any()) for b, e in spans)
    return {"gate": ask.get("gate", "thesis"), "requests": len(spans), "answered": answered,
            "asking_ticks": int(asked.sum()),
            "asking_ticks_by_reason": {name: int(np.count_nonzero(asked & (reason == k)))
                                       for k, name in enumerate(core.ASK_REASONS) if k > 0}}


def write_files(session: Session, out: Path, source: str, *, plots: bool = True,
                extra: Mapping[str, Any] | None = None) -> list[Path]:
    """What `run` writes (log.csv, summary.json, scenario.json, plots) plus inputs.csv and the
    learner's checkpoint learner.ckpt. Returns the paths written."""
    from ..commands.run_command import finite_or_none, plot_belief, plot_trajectory

    result = session.result()
    written = []
    runs.write_log_csv(result.log, out / "log.csv")
    written.append(out / "log.csv")
    (out / "summary.json").write_text(json.dumps(finite_or_none(summary(session, source, extra)), indent=1) + "\n")
    written.append(out / "summary.json")
    (out / "scenario.json").write_text(json.dumps(result.spec, indent=1, sort_keys=True) + "\n")
    written.append(out / "scenario.json")
    write_inputs(session.inputs, out / "inputs.csv")
    written.append(out / "inputs.csv")
    core.save_model(session.learner, str(out / "learner.ckpt"))
    written.append(out / "learner.ckpt")
    if session.ask_rule is not None:
        path = ask_state_path(out / "learner.ckpt")
        path.write_text(session.ask_rule.state_json() + "\n")
        written.append(path)
    if plots and session.ticks:
        written.append(plot_belief(result, out / "belief.png"))
        written.append(plot_trajectory(result, out / "trajectory.png"))
    return written
