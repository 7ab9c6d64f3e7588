"""`rapidadapt teach SCENARIO|FILE`: teach the robot yourself, with the keyboard or a joystick.

While a key (or the stick) is held, that behavior is the tick's demonstration; with nothing held
the robot drives itself on argmax Bel. The real ControlLoop runs each tick, paced in realtime at the
scenario's rate. A session writes what `run` writes (log.csv, summary.json, scenario.json, plots),
the learner's checkpoint learner.ckpt, and inputs.csv (one row per tick: time, behavior held or -1,
restart). `--replay inputs.csv` runs the recorded session again (without a window with --headless
or where there is no display), giving the same log.csv byte for byte; `--resume CHECKPOINT`
continues a learner saved by an earlier session.

`--ask [GATE]` lets the robot ask for help (design.md §4.12): while it asks, the window shows the
request and its reason, and a chime sounds at the start of each request (`--no-sound`: silent).
The log gains `asked` and `ask_reason`, the summary how many requests were answered."""
from __future__ import annotations

import argparse
import json
import signal
import sys
import time
from pathlib import Path
from typing import Any

from .. import _core as core
from .common import output_folder, positive_float
from .run_command import add_scenario_options, finite_or_none, spec_from_args

RULE_OPTIONS = ("rule", "theta", "u", "criterion", "forget")


def _threshold(text: str) -> float:
    value = positive_float(text)
    if not value < 1.0:
        raise argparse.ArgumentTypeError(f"{text} is out of range: allowed are 0 < threshold < 1 (of full deflection)")
    return value


def _check_options(args: argparse.Namespace) -> None:
    if args.headless and args.replay is None:
        raise ValueError("--headless needs --replay inputs.csv: without a window nobody can give input")
    if args.screenshot is not None and args.headless:
        raise ValueError("--screenshot needs the window: leave out --headless")
    if args.resume is not None:
        given = [f"--{o}" for o in RULE_OPTIONS if getattr(args, o) is not None]
        if given:
            raise ValueError(f"{', '.join(given)} cannot be combined with --resume: the resumed learner keeps the "
                             f"keeping rule it was saved with")


class _Stop:
    """SIGINT / SIGTERM end the session like Q: the tick in progress finishes, files are written."""

    def __init__(self) -> None:
        self.requested = False
        self._old: dict[int, Any] = {}

    def __enter__(self) -> "_Stop":
        for sig in (signal.SIGINT, signal.SIGTERM):
            try:
                self._old[sig] = signal.signal(sig, self._handler)
            except ValueError:  # not the main thread
                pass
        return self

    def _handler(self, signum: int, frame: Any) -> None:  # noqa: ARG002
        self.requested = True

    def __exit__(self, *exc: Any) -> None:
        for sig, old in self._old.items():
            signal.signal(sig, old)

    def __call__(self) -> bool:
        return self.requested


def _teach(args: argparse.Namespace) -> int:
    from ..teach import session as ts
    from ..teach import window as tw
    from ..teach.inputs import InputState

    _check_options(args)
    spec = spec_from_args(args)
    if args.ask is not None:  # the robot asks; the person answers (or not) by holding a key
        spec = {**spec, "ask": {**(spec.get("ask") or {}), "gate": args.ask}}
    learner, ask_state = None, None
    if args.resume is not None:
        learner, spec = ts.load_resumed(args.resume, spec)
        if spec.get("ask") is not None:
            ask_state = ts.load_ask_state(args.resume)
    rows = None
    rate = float(spec["rate_hz"])
    max_ticks = None
    if args.replay is not None:
        rows = ts.read_inputs(args.replay, int(spec["learner"]["behaviors"]))
        max_ticks = len(rows) if args.duration is None else min(len(rows), int(round(args.duration * rate)))
    headless = args.headless or (rows is not None and not tw.has_display())
    pygame = None
    if not headless:
        pygame = tw.load_pygame()
        if not tw.has_display():
            raise ValueError(tw.NO_DISPLAY)
    out = output_folder(args.out)
    session = ts.Session(spec, learner, max_ticks, ask_state)
    extra: dict[str, Any] = {"replay": str(args.replay) if rows is not None else None,
                             "resumed_from": str(args.resume) if args.resume is not None else None}
    if args.resume is not None:
        core.save_model(session.learner, str(out / "resumed_from.ckpt"))  # the starting learner, for replays
        if ask_state is not None:
            ts.ask_state_path(out / "resumed_from.ckpt").write_text(ask_state)
    start = time.perf_counter()
    ended = "duration"
    with _Stop() as stop:
        if headless:
            session.replay(rows, str(args.replay))
        else:
            title = f"rapidadapt teach {spec.get('name', args.scenario)}" + (" (replay)" if rows is not None else "")
            window = tw.Window(pygame, session, title)
            try:
                chime = None if args.no_sound or session.ask_rule is None else tw.Chime(pygame)
                status, meter = tw.interactive(window, session, InputState(session.behaviors, args.stick_threshold),
                                               replay=rows, replay_source=str(args.replay), stop=stop, chime=chime)
                if chime is not None:
                    extra["sound"] = chime.how
                if args.screenshot is not None:
                    window.save(args.screenshot)
            finally:
                window.close()
            extra["latency"] = meter.stats(session.period)
            extra["late_ticks"] = status.overruns
        if not session.done:
            ended = "signal" if stop() else "quit"
    extra["ended"] = ended
    wall = time.perf_counter() - start
    written = ts.write_files(session, out, args.scenario, plots=not args.no_plots, extra=extra)
    summary = finite_or_none(ts.summary(session, args.scenario, extra))
    if args.json:
        print(json.dumps({**summary, "wall_s": wall}, indent=1))
    else:
        t = summary["teach"]
        print(f"session       {summary['scenario']} (seed {summary['seed']}, {summary['rule']}), ended by {ended}")
        print(f"ticks         {summary['ticks']} at {summary['rate_hz']:g} Hz ({summary['simulated_s']:.2f} s, "
              f"wall {wall:.2f} s)")
        print(f"taught ticks  {t['input_ticks']} ({', '.join(f'{k} {v}' for k, v in t['taught'].items())})")
        print(f"robot ticks   {t['robot_ticks']} ({', '.join(f'{k} {v}' for k, v in t['robot_actions'].items())})")
        print(f"kept data     {summary['kept']:g}")
        if "asking" in t:
            a = t["asking"]
            reasons = ", ".join(f"{k} {v}" for k, v in a["asking_ticks_by_reason"].items())
            print(f"robot asked   {a['requests']} requests ({a['asking_ticks']} ticks: {reasons}), "
                  f"{a['answered']} answered")
        lat = t.get("latency") or {}
        if lat.get("events"):
            print(f"latency       input->tick p50 {lat['p50_ms']:.1f} ms, p99 {lat['p99_ms']:.1f} ms "
                  f"({lat['p99_periods']:.2f} periods, {lat['events']} input events)")
    for path in written:
        print(f"wrote {path}", file=sys.stderr if args.json else sys.stdout)
    if args.screenshot is not None:
        print(f"wrote {args.screenshot}", file=sys.stderr if args.json else sys.stdout)
    return 0


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "teach", help="teach the robot yourself: drive with the keyboard or a joystick, let go, watch it adapt",
        description="Opens a window on the scenario's world. Hold a key (or push the stick) to demonstrate a "
                    "behavior; let go and the robot drives itself by argmax Bel. Writes DIR/log.csv, summary.json, "
                    "scenario.json, inputs.csv, learner.ckpt and, unless --no-plots, belief.png and trajectory.png.",
        epilog="keys: arrows or WASD = forward, left, right (1-9: behavior 1-9); Space pause; R restart the "
               "episode; Q, Esc or closing the window: end (files written, as on Ctrl-C)")
    add_scenario_options(p, out="results/teach")
    p.add_argument("--forget", choices=("switch", "none"), default=None,
                   help="significance rule's store: 'switch' forgets another behavior's oldest datum when one is kept "
                        "(bounded), 'none' keeps every kept datum, which holds a mixed policy such as avoid "
                        "(default: the scenario's)")
    p.add_argument("--replay", type=Path, default=None, metavar="INPUTS_CSV",
                   help="run a recorded session again from its inputs.csv (same scenario options: the same log.csv)")
    p.add_argument("--headless", action="store_true", help="with --replay: no window, as fast as possible")
    p.add_argument("--resume", type=Path, default=None, metavar="CHECKPOINT",
                   help="continue teaching a learner saved earlier (a session's learner.ckpt or ra.save_model)")
    p.add_argument("--ask", nargs="?", const="thesis", default=None, choices=("thesis", "cba", "thrifty", "never"),
                   metavar="GATE", help="the robot asks for help, shown in the window with a chime; GATE decides when: "
                                        "thesis (default: unfamiliar, ambiguous, contradicted), cba, thrifty, never "
                                        "(design.md §4.12)")
    p.add_argument("--no-sound", action="store_true", help="with --ask: no chime, only the request on screen")
    p.add_argument("--stick-threshold", type=_threshold, default=0.5, metavar="X",
                   help="joystick deflection that counts as input, 0 < X < 1 (default 0.5)")
    p.add_argument("--screenshot", type=Path, default=None, metavar="PNG", help="save the window's last frame")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument("--no-plots", action="store_true", help="skip belief.png and trajectory.png")
    p.set_defaults(handler=_teach)
