"""`rapidadapt teach`: a person's input as the teacher of the real ControlLoop. Window tests run
headless on SDL's dummy video driver with posted key events; the rest replay inputs.csv files."""
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import rapidadapt as ra
from rapidadapt.cli import main
from rapidadapt.experiments import runs
from rapidadapt.teach import InputRow, InputState, Session, read_inputs, stick_behavior, write_files, write_inputs


def _spec(name="policy_static", **overrides):
    return runs.with_overrides(runs.load_spec(name), **overrides)


def _scripted(spec, policies, let_go_tick):
    """A session taught by a scripted person: at tick k, hold what policies(k) ("avoid" /
    "approach") does in the state the robot is in, until let_go_tick; then nothing. Returns the
    session and what each policy wanted at every tick."""
    s = Session(spec)
    wanted = {"avoid": [], "approach": []}
    while not s.done:
        k = s.ticks
        for p in wanted:
            wanted[p].append(ra.PolicyTeacher.act(p, s.world))
        s.tick(wanted[policies(k)][-1] if k < let_go_tick else None)
    return s, {p: np.asarray(w) for p, w in wanted.items()}


def _replay(tmp_path, session, scenario_args, name="replay"):
    rec = tmp_path / "recorded"
    rec.mkdir(exist_ok=True)
    write_files(session, rec, scenario_args[0], plots=False)
    out = tmp_path / name
    assert main(["teach", *scenario_args, "--replay", str(rec / "inputs.csv"), "--headless", "--out", str(out),
                 "--no-plots"]) == 0
    return rec, out


# --- input mapping --------------------------------------------------------------------------

def test_stick_threshold_and_key_priority():
    assert stick_behavior(0.0, 0.0) is None and stick_behavior(0.3, -0.4) is None
    assert stick_behavior(0.0, -0.8) == 0 and stick_behavior(-0.7, -0.2) == 1 and stick_behavior(0.9, 0.1) == 2
    assert stick_behavior(0.0, 0.9) is None  # pulled back: no reverse behavior, no input
    assert stick_behavior(-0.6, -0.8) == 0 and stick_behavior(-0.8, -0.6) == 1  # the larger deflection wins
    state = InputState(3)
    assert state.current() is None
    assert state.press(100, 0) and state.press(101, 1) and state.current() == 1  # the latest held key wins
    assert state.release(101) and state.current() == 0
    assert not state.press(102, 5)  # no such behavior: ignored
    assert state.release(100) and state.current() is None
    assert state.stick(0.9, 0.0) and state.current() == 2
    assert state.press(100, 0) and state.current() == 0  # a key beats the stick
    assert state.release(100) and state.current() == 2


def test_inputs_csv_round_trip_and_errors(tmp_path):
    rows = [InputRow(0.0, -1, False), InputRow(0.05, 1, False), InputRow(0.15000000000000002, 2, True)]
    write_inputs(rows, tmp_path / "inputs.csv")
    assert (tmp_path / "inputs.csv").read_text().splitlines()[0] == "time,behavior,restart"
    assert read_inputs(tmp_path / "inputs.csv") == rows
    (tmp_path / "two.csv").write_text("time,behavior\n0,-1\n0.05,0\n")
    assert read_inputs(tmp_path / "two.csv") == [InputRow(0.0, -1, False), InputRow(0.05, 0, False)]
    for text, words in (("t,b\n", "first line"), ("time,behavior\n0,x\n", "line 2"),
                        ("time,behavior\n0,3\n", "behavior 3"), ("time,behavior\n0,1,1\n", "3 fields")):
        (tmp_path / "bad.csv").write_text(text)
        with pytest.raises(ValueError, match=words):
            read_inputs(tmp_path / "bad.csv", behaviors=3)


# --- the test: teach avoid by hand, let go, the robot avoids ----------------------------

def test_taught_avoid_is_what_the_robot_does_after_letting_go(tmp_path):
    # 60 s of avoid held by the "person", then 60 s hands off. The store must hold a mixed policy
    # ("sensor far" is mostly forward with a turn now and then), so forget="none" (see README).
    args = ["policy_static", "--duration", "120", "--forget", "none"]
    spec = _spec(duration_s=120, forget="none")
    session, wanted = _scripted(spec, lambda k: "avoid", 1200)
    rec, out = _replay(tmp_path, session, args)
    assert (out / "log.csv").read_bytes() == (rec / "log.csv").read_bytes()
    assert (out / "inputs.csv").read_bytes() == (rec / "inputs.csv").read_bytes()
    log = runs.read_log_csv(out / "log.csv")
    inputs = read_inputs(out / "inputs.csv")
    held = np.asarray([r.behavior for r in inputs])
    # the taught ticks are exactly the ones with input, and they demonstrate the input
    assert len(held) == 2400 and np.array_equal(log["teaching"], held >= 0)
    assert np.array_equal(held[:1200], wanted["avoid"][:1200]) and (held[1200:] == -1).all()
    assert np.array_equal(log["demonstrated"], held) and np.array_equal(log["command"], held)
    assert np.array_equal(log["action"][:1200], held[:1200])
    # hands off: the robot's own actions follow avoid, on the ticks where avoid turns too
    auto = slice(1200, None)
    action, avoid = log["action"][auto], wanted["avoid"][auto]
    turning = avoid != 0
    assert turning.sum() >= 50
    assert np.mean(action[turning] == avoid[turning]) >= 0.95
    assert np.mean(action == avoid) >= 0.95
    assert np.array_equal(log["action"][auto], log["predicted"][auto])  # argmax Bel, no demonstration
    summary = json.loads((out / "summary.json").read_text())
    assert summary["teach"]["input_ticks"] == 1200 and summary["teach"]["robot_ticks"] == 1200
    assert summary["taught_ticks"] == 1200 and summary["teach"]["replay"].endswith("inputs.csv")


def test_switch_from_avoid_to_approach_with_the_scenario_rule(tmp_path):
    # the scenario's own rule (significance, forget="switch"): avoid 30 s, approach 30 s, let go
    spec = _spec(duration_s=90)
    session, wanted = _scripted(spec, lambda k: "avoid" if k < 600 else "approach", 1200)
    rec, out = _replay(tmp_path, session, ["policy_static", "--duration", "90"])
    log = runs.read_log_csv(out / "log.csv")
    auto = slice(1200, None)
    action, approach, avoid = log["action"][auto], wanted["approach"][auto], wanted["avoid"][auto]
    informative = approach != avoid
    assert informative.sum() >= 50
    assert np.mean(action[informative] == approach[informative]) >= 0.95


@pytest.mark.parametrize("scenario,rule", [
    ("policy_static", "significance"), ("policy_dynamic", "keep_all"), ("preference_corridor", "window:22"),
    ("preference_tjunction", "forgetting:0.95"), ("preference_peoplebot", None)])
def test_every_learner_and_rule_replays_byte_for_byte(tmp_path, scenario, rule):
    rule_args = [] if rule is None else ["--rule", rule]
    spec = _spec(scenario, duration_s=20, rule=rule)
    s = Session(spec)
    rng = np.random.default_rng(3)
    b = None
    while not s.done:
        if rng.random() < 0.05:
            b = None if rng.random() < 0.4 else int(rng.integers(0, s.behaviors))
        if s.ticks == 50:
            s.restart()
        s.tick(b)
    rec, out = _replay(tmp_path, s, [scenario, "--duration", "20", *rule_args])
    assert (out / "log.csv").read_bytes() == (rec / "log.csv").read_bytes()
    assert sum(r.restart for r in read_inputs(out / "inputs.csv")) == 1
    assert (out / "learner.ckpt").read_bytes() == (rec / "learner.ckpt").read_bytes()
    assert json.loads((out / "scenario.json").read_text())["learner"]["rule"] == spec["learner"]["rule"]


def test_resume_continues_the_saved_learner(tmp_path):
    spec = _spec(duration_s=10)
    first, _ = _scripted(spec, lambda k: "avoid", 200)
    day1 = tmp_path / "day1"
    day1.mkdir()
    write_files(first, day1, "policy_static", plots=False)
    # day 2: a session on the saved learner, then its replay from the copy it keeps
    learner = ra.load_model(str(day1 / "learner.ckpt"))
    second = Session(spec, learner)
    for k in range(100):
        second.tick(1 if k % 3 == 1 else None)
    day2 = tmp_path / "day2"
    day2.mkdir()
    write_files(second, day2, "policy_static", plots=False)
    np.testing.assert_array_equal(second.log()["prior"][0], first.learner.prior())
    out = tmp_path / "again"
    assert main(["teach", "policy_static", "--duration", "10", "--resume", str(day1 / "learner.ckpt"),
                 "--replay", str(day2 / "inputs.csv"), "--headless", "--out", str(out), "--no-plots"]) == 0
    assert (out / "log.csv").read_bytes() == (day2 / "log.csv").read_bytes()
    assert (out / "resumed_from.ckpt").read_bytes() == (day1 / "learner.ckpt").read_bytes()
    assert (out / "learner.ckpt").read_bytes() == (day2 / "learner.ckpt").read_bytes()


# --- bad options: one line, status 2 -----------------------------------------------------------

def _error(capsys, argv):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("rapidadapt: error:") and "\n" not in err and "Traceback" not in err
    return err


def test_bad_options_give_one_line_errors(tmp_path, capsys, monkeypatch):
    inputs = tmp_path / "inputs.csv"
    write_inputs([InputRow(0.0, 1, False), InputRow(0.1, 1, False)], inputs)
    assert "needs --replay" in _error(capsys, ["teach", "policy_static", "--headless", "--out", str(tmp_path)])
    assert "no such file" in _error(capsys, ["teach", "policy_static", "--replay", str(tmp_path / "x.csv"),
                                             "--headless"])
    # recorded at 10 Hz, replayed at 20 Hz
    assert "another scenario or --rate" in _error(capsys, ["teach", "policy_static", "--replay", str(inputs),
                                                            "--headless", "--out", str(tmp_path / "o")])
    assert "no such file" in _error(capsys, ["teach", "policy_static", "--resume", str(tmp_path / "x.ckpt"),
                                             "--replay", str(inputs), "--headless"])
    ra.save_model(ra.PreferenceLearner(3), str(tmp_path / "pref.ckpt"))
    assert "preference learner" in _error(capsys, ["teach", "policy_static", "--resume", str(tmp_path / "pref.ckpt"),
                                                   "--replay", str(inputs), "--headless"])
    (tmp_path / "junk.ckpt").write_text("not a checkpoint\n")
    _error(capsys, ["teach", "policy_static", "--resume", str(tmp_path / "junk.ckpt"), "--replay", str(inputs),
                    "--headless"])
    assert "--resume" in _error(capsys, ["teach", "policy_static", "--resume", str(tmp_path / "pref.ckpt"),
                                         "--rule", "keep_all", "--replay", str(inputs), "--headless"])
    assert "significance" in _error(capsys, ["teach", "policy_static", "--rule", "keep_all", "--forget", "none",
                                             "--replay", str(inputs), "--headless"])
    assert "built-in scenario" in _error(capsys, ["teach", "no_such_scenario"])
    with pytest.raises(SystemExit) as e:
        main(["teach", "policy_static", "--stick-threshold", "1.5"])
    assert e.value.code == 2


def test_missing_display_and_missing_pygame(tmp_path, capsys, monkeypatch):
    for var in ("DISPLAY", "WAYLAND_DISPLAY", "SDL_VIDEODRIVER"):
        monkeypatch.delenv(var, raising=False)
    monkeypatch.setattr(sys, "platform", "linux")
    assert "no display" in _error(capsys, ["teach", "policy_static", "--out", str(tmp_path)])
    monkeypatch.setitem(sys.modules, "pygame", None)  # import pygame now raises ImportError
    assert "pip install 'rapidadapt[teach]'" in _error(capsys, ["teach", "policy_static", "--out", str(tmp_path)])
    # a replay needs neither: without a display it runs headless
    write_inputs([InputRow(0.0, 1, False), InputRow(0.05, -1, False)], tmp_path / "inputs.csv")
    assert main(["teach", "policy_static", "--replay", str(tmp_path / "inputs.csv"), "--out", str(tmp_path / "o"),
                 "--no-plots"]) == 0
    assert runs.read_log_csv(tmp_path / "o" / "log.csv")["teaching"].tolist() == [True, False]


# --- the window, headless (SDL dummy driver), with posted key events ---------------------------

@pytest.fixture
def pygame(monkeypatch):
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    monkeypatch.setenv("SDL_AUDIODRIVER", "dummy")
    return pytest.importorskip("pygame")


def _window_session(pygame, spec, script, **kw):
    """Runs the window loop; script[k] is a list of events to post after tick k."""
    from rapidadapt.teach import window as tw

    session = Session(spec)
    win = tw.Window(pygame, session, "test")
    ticks_at = {}

    def on_tick(k):
        ticks_at[k] = time.perf_counter()
        for ev in script.get(k, []):
            ev() if callable(ev) else pygame.event.post(ev)
    try:
        status, meter = tw.interactive(win, session, InputState(session.behaviors), on_tick=on_tick, **kw)
    finally:
        win.close()
    return session, status, meter, ticks_at


def test_window_posted_keys_teach_those_ticks_and_replay_identically(tmp_path, pygame):
    key = lambda t, k: pygame.event.Event(t, key=k)  # noqa: E731
    down, up = pygame.KEYDOWN, pygame.KEYUP
    script = {5: [key(down, pygame.K_LEFT)], 15: [key(down, pygame.K_w)], 20: [key(up, pygame.K_w)],
              25: [key(up, pygame.K_LEFT)], 30: [key(down, pygame.K_d)], 35: [key(up, pygame.K_d)],
              40: [key(down, pygame.K_r)], 45: [key(down, pygame.K_a), key(down, pygame.K_q)]}
    spec = _spec(duration_s=10, rate_hz=50)
    session, status, meter, _ = _window_session(pygame, spec, script)
    held = [r.behavior for r in session.inputs]
    # events posted after tick k are used by tick k + 1 (index k)
    assert held == [-1] * 5 + [1] * 10 + [0] * 5 + [1] * 5 + [-1] * 5 + [2] * 5 + [-1] * 10
    assert session.ticks == 45  # Q after tick 45 ends it; the A in the same batch never reached a tick
    assert [k for k, r in enumerate(session.inputs) if r.restart] == [40] and session.restarts == 1
    # every change of the held behavior that a tick used was measured (A, pressed with Q, was not used)
    assert meter.stats(session.period)["events"] == 6
    log = session.log()
    assert np.array_equal(log["teaching"], np.asarray(held) >= 0)
    out = tmp_path / "s"
    out.mkdir()
    write_files(session, out, "policy_static", plots=False)
    again = tmp_path / "again"
    assert main(["teach", "policy_static", "--duration", "10", "--rate", "50", "--replay", str(out / "inputs.csv"),
                 "--headless", "--out", str(again), "--no-plots"]) == 0
    assert (again / "log.csv").read_bytes() == (out / "log.csv").read_bytes()


def test_window_pause_stops_the_ticks(pygame):
    import threading

    space = pygame.event.Event(pygame.KEYDOWN, key=pygame.K_SPACE)
    timer = threading.Timer(0.4, lambda: pygame.event.post(space))
    script = {3: [space, timer.start]}  # pause after tick 3, unpause 0.4 s later
    session, status, _, ticks_at = _window_session(pygame, _spec(duration_s=0.5, rate_hz=20), script)
    timer.join()
    assert session.ticks == 10 and not status.paused
    assert ticks_at[4] - ticks_at[3] >= 0.3  # no tick while paused


def test_window_stick_input(pygame):
    from rapidadapt.teach import window as tw

    session = Session(_spec(duration_s=1, rate_hz=20))
    win = tw.Window(pygame, session, "test")

    class Stick:  # what pygame.joystick.Joystick gives, for the axis event's instance id
        def __init__(self):
            self.x, self.y = 0.0, 0.0
        def get_instance_id(self): return 7
        def get_numaxes(self): return 2
        def get_axis(self, i): return self.x if i == 0 else self.y
    stick = Stick()
    win.joysticks = [stick]

    def on_tick(k):
        if k in (3, 6, 9):
            stick.x, stick.y = {3: (-0.9, 0.0), 6: (0.2, -0.3), 9: (0.0, -1.0)}[k]
            pygame.event.post(pygame.event.Event(pygame.JOYAXISMOTION, instance_id=7, axis=0, value=stick.x))
    try:
        tw.interactive(win, session, InputState(3), on_tick=on_tick)
    finally:
        win.close()
    assert [r.behavior for r in session.inputs] == [-1] * 3 + [1] * 3 + [-1] * 3 + [0] * 11


def test_cli_window_session_and_its_replay(tmp_path, pygame):
    out = tmp_path / "live"
    assert main(["teach", "preference_corridor", "--duration", "1", "--out", str(out), "--no-plots",
                 "--screenshot", str(tmp_path / "w.png")]) == 0
    for name in ("log.csv", "summary.json", "scenario.json", "inputs.csv", "learner.ckpt"):
        assert (out / name).stat().st_size > 0, name
    assert (tmp_path / "w.png").read_bytes()[:4] == b"\x89PNG"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["ticks"] == 20 and summary["teach"]["ended"] == "duration"
    again = tmp_path / "again"
    assert main(["teach", "preference_corridor", "--replay", str(out / "inputs.csv"), "--headless",
                 "--out", str(again), "--no-plots"]) == 0
    assert (again / "log.csv").read_bytes() == (out / "log.csv").read_bytes()


def test_sigint_ends_the_session_cleanly(tmp_path, pygame):
    out = tmp_path / "s"
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy", "SDL_AUDIODRIVER": "dummy"}
    proc = subprocess.Popen([sys.executable, "-m", "rapidadapt", "teach", "policy_static", "--duration", "600",
                             "--out", str(out), "--no-plots"], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.time() + 60
    while not (out / "scenario.json").exists() and time.time() < deadline:  # not written yet: wait for ticks
        time.sleep(0.2)
        if proc.poll() is not None or time.time() > deadline - 55:
            break
    time.sleep(1.0)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 0, stderr.decode()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["teach"]["ended"] == "signal" and summary["ticks"] > 0
    assert len(runs.read_log_csv(out / "log.csv")["time"]) == summary["ticks"]
    assert ra.load_model(str(out / "learner.ckpt")).behaviors == 3


@pytest.mark.parametrize("policy", ["avoid", "approach"])
def test_the_default_learner_keeps_what_a_person_taught(policy):
    """README ("What the robot keeps of what you taught"): with policy_static's own learner (the
    state learner), 60 s of the levels policy held by a person, then 60 s hands off: the robot
    does what was taught on every hands-off tick."""
    for seed in (1, 2):
        s = Session(_spec(duration_s=120, seed=seed))
        wanted = []
        while not s.done:
            wanted.append(ra.PolicyTeacher.act_levels(policy, [int(x) for x in s.world.states()]))
            s.tick(wanted[-1] if s.ticks < 1200 else None)
        action = np.array([int(r["action"][0]) for r in s.rows])
        assert s.learner.kind == "state"
        assert np.mean(action[1200:] == np.array(wanted[1200:])) >= 0.95


# --- the robot that asks (--ask, design.md §4.12) ----------------------------------------------

def _answers_when_asked(spec, policy="avoid"):
    """A session whose scripted person answers only when the robot asks: on the tick after a
    request (the request is on screen from then), and as long as it keeps asking, they hold what
    the levels `policy` does in the state sensed last; otherwise nothing."""
    s = Session(spec)
    asked_last = False
    while not s.done:
        b = ra.PolicyTeacher.act_levels(policy, s.world.states()) if asked_last else None
        asked_last = bool(s.tick(b)["asked"][0])
    return s


def ts_summary(session):
    from rapidadapt.teach import session as ts

    return ts.summary(session, "test")


def test_a_person_who_answers_only_when_asked_teaches_avoid(tmp_path):
    spec = {**_spec(duration_s=120), "ask": {"gate": "thesis"}}
    s = _answers_when_asked(spec)
    log = s.log()
    held = np.asarray([r.behavior for r in s.inputs]) >= 0
    asked = np.asarray(log["asked"], dtype=bool)
    reason = np.asarray(log["ask_reason"])
    assert asked.any() and set(np.unique(reason[asked])) <= {1, 2, 3} and (reason[~asked] == 0).all()
    # every answer followed a request: the person held a key only on the tick after an asking tick
    assert (held[1:] <= asked[:-1]).all() and not held[0]
    want = np.asarray([ra.PolicyTeacher.act_levels("avoid", row) for row in log["states"]])
    own = ~held
    second = np.arange(len(held)) >= len(held) // 2
    assert held.mean() < 0.25  # a quarter of the ticks or fewer were taught
    assert (np.asarray(log["action"])[own & second] == want[own & second]).mean() >= 0.95
    assert asked[second].mean() < asked[~second].mean()  # it asks less once it knows
    t = ts_summary(s)["teach"]["asking"]
    spans = np.flatnonzero(np.diff(np.concatenate([[0], asked.astype(int)])) == 1)
    assert t["requests"] == len(spans) and t["answered"] == t["requests"]  # this person answers every one
    assert t["asking_ticks"] == int(asked.sum()) and sum(t["asking_ticks_by_reason"].values()) == t["asking_ticks"]
    # the recorded session replays with the robot asking exactly as before
    rec, out = _replay(tmp_path, s, ["policy_static", "--duration", "120", "--ask"])
    assert (out / "log.csv").read_bytes() == (rec / "log.csv").read_bytes()
    assert {"asked", "ask_reason"} <= set(runs.read_log_csv(out / "log.csv"))
    assert (out / "learner.ask.json").read_text() == (rec / "learner.ask.json").read_text()


def test_a_resumed_session_asks_as_the_saved_rule_would(tmp_path, capsys):
    spec = {**_spec(duration_s=10), "ask": {"gate": "thesis"}}
    first = _answers_when_asked(spec)
    day1 = tmp_path / "day1"
    day1.mkdir()
    write_files(first, day1, "policy_static", plots=False)
    state = json.loads((day1 / "learner.ask.json").read_text())
    assert state["tick"] == first.ticks == 200
    # day 2 resumes the learner and the rule: the rule's tick count goes on from 200
    out = tmp_path / "day2"
    write_inputs([InputRow(k * 0.05, -1, False) for k in range(20)], tmp_path / "none.csv")
    assert main(["teach", "policy_static", "--duration", "1", "--ask", "--resume", str(day1 / "learner.ckpt"),
                 "--replay", str(tmp_path / "none.csv"), "--headless", "--out", str(out), "--no-plots"]) == 0
    assert json.loads((out / "learner.ask.json").read_text())["tick"] == 220
    assert (out / "resumed_from.ask.json").read_text() == (day1 / "learner.ask.json").read_text()
    # a damaged rule state is a one-line error and nothing is written over
    (day1 / "learner.ask.json").write_text('{"tick": "many"}')
    again = tmp_path / "again"
    err = _error(capsys, ["teach", "policy_static", "--duration", "1", "--ask", "--resume", str(day1 / "learner.ckpt"),
                          "--replay", str(tmp_path / "none.csv"), "--headless", "--out", str(again), "--no-plots"])
    assert "ask rule state" in err
    assert not (again / "log.csv").exists()
    with pytest.raises(ValueError, match="ask state"):
        first.ask_rule.restore_state("not json")
    assert first.ask_rule.ticks == 200  # a failed restore leaves the rule as it was
    with pytest.raises(SystemExit) as e:
        main(["teach", "policy_static", "--ask", "sometimes"])
    assert e.value.code == 2


class _CountingChime:
    how = "counted"

    def __init__(self):
        self.rings = 0

    def ring(self):
        self.rings += 1


def test_window_shows_each_request_and_chimes_once_per_request(tmp_path, pygame):
    from rapidadapt.teach import window as tw

    spec = {**_spec(duration_s=3, rate_hz=20), "ask": {"gate": "thesis"}}
    session = Session(spec)
    win = tw.Window(pygame, session, "test")
    chime = _CountingChime()
    frames = {}

    key = lambda t, k: pygame.event.Event(t, key=k)  # noqa: E731
    script = {3: key(pygame.KEYDOWN, pygame.K_UP), 30: key(pygame.KEYUP, pygame.K_UP)}  # answers the first request

    def on_tick(k):  # the frame of the first tick that asks, and the same row not asking
        if k in script:
            pygame.event.post(script[k])
        row = session.rows[-1]
        if bool(row["asked"][0]) and not frames:
            for asked in (True, False):
                win.draw({**row, "asked": np.asarray([asked])}, tw.Status())
                frames[asked] = pygame.surfarray.array3d(win.surface).copy()
    try:
        status, _ = tw.interactive(win, session, InputState(session.behaviors), on_tick=on_tick, chime=chime)
    finally:
        win.close()
    asked = np.asarray(session.log()["asked"], dtype=bool)
    requests = int(np.count_nonzero(np.diff(np.concatenate([[0], asked.astype(int)])) == 1))
    assert requests >= 2 and status.requests == requests and chime.rings == requests
    # the request's frame around the arena: the top-left corner pixel is the request colour only while asking
    assert tuple(frames[True][1, 1]) == tw.REQUEST_COLOR and tuple(frames[False][1, 1]) != tw.REQUEST_COLOR
    real = tw.Chime(pygame)  # SDL's dummy audio driver: a mixer exists, so it is a chime, and ringing is safe
    assert real.how == "chime"
    real.ring()
    assert real.rings == 1
