"""Full control ticks (world + learning + inference + log) and realtime pacing (issue 7, items 4-5).

Ticks: the policy_static_thesis scenario (avoid -> approach, 8 ray casts, 3 physics sub-steps, a policy
learner with 9 evidence stores) run by rapidadapt-run, by ControlLoop.run from Python, and by the
plain Python loop a user would write without our loop (same world, teacher and learner calls). All
three run the same simulated duration, i.e. the same ticks of the same run: the plain loop's
trajectory is checked equal to ControlLoop.run's pose log (the robot is in contact on most ticks
late in the run, so a shorter run would be cheaper per tick). The sides alternate their order from
block to block; ratios are taken pair by pair within a block.
Quiet timer: rapidadapt-run against the same executable built with Box2D's own step timers
(rapidadapt-run-box2d-timers beside it, or RAPIDADAPT_RUN_BOX2D_TIMERS), on policy_static (the robot
moves) and policy_static_thesis (mostly in contact); both must write the same log. RAPIDADAPT_RUN
names the rapidadapt-run to measure (default: the one beside the Python running this).
Lateness: rapidadapt-run with realtime pacing at 20 Hz and 200 Hz (3 interleaved blocks of 20 s
each; 1 s in --quick), beside an idle pacing loop (the same pacing, no tick) at the same rate and
priority: what both show is the machine's scheduling, not the tick."""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from protocol import median, parse_args, ratio, row, write_rows  # noqa: E402

import rapidadapt as ra  # noqa: E402
from rapidadapt import _bench  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SPIN_US = 200.0  # ControlLoop's default spin_us (what rapidadapt-run paces with)


def executable() -> str:
    for c in (os.environ.get("RAPIDADAPT_RUN"), Path(sys.executable).parent / "rapidadapt-run",  # the one named wins
              shutil.which("rapidadapt-run"), ROOT / "build" / "dev" / "rapidadapt-run"):
        if c and Path(c).is_file() and os.access(c, os.X_OK):
            return str(c)
    raise SystemExit("rapidadapt-run not found (pip install . puts it beside python; or set RAPIDADAPT_RUN)")


def executable_with_box2d_timers() -> str | None:
    """rapidadapt-run built with Box2D's own step timers (CMake target rapidadapt-run-box2d-timers,
    beside rapidadapt-run in a build folder; not installed): the alternative to the quiet timer."""
    # Only beside the rapidadapt-run measured (the same build), or named explicitly.
    for c in (os.environ.get("RAPIDADAPT_RUN_BOX2D_TIMERS"), str(Path(executable()).with_name("rapidadapt-run-box2d-timers"))):
        if c and Path(c).is_file() and os.access(c, os.X_OK):
            return str(c)
    return None


def run_exe(*args, exe: str | None = None) -> dict:
    out = subprocess.run([exe or executable(), *map(str, args), "--json"], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def exe_us_per_tick(seconds: float, scenario: str = "policy_static_thesis", exe: str | None = None) -> float:
    summary = run_exe(scenario, "--duration", seconds, exe=exe)
    return 1e6 * summary["wall_s"] / summary["executed_ticks"]


def timer_rows(quick: bool) -> list[dict]:
    """rapidadapt-run's tick with the quiet b2Timer (cpp/apps/box2d_timer.cpp) against the same
    executable with Box2D's timers, on policy_static (the robot moves among the box and walls),
    policy_dynamic (three wanderers, the state learner's tree) and policy_static_thesis (pinned to
    a wall: in contact), interleaved rounds, same duration."""
    other = executable_with_box2d_timers()
    if other is None:
        print("bench_loop: rapidadapt-run-box2d-timers not built (ninja -C build/dev rapidadapt-run-box2d-timers); "
              "the timer rows are left out", file=sys.stderr)
        return []
    seconds, blocks = (300.0, 3) if quick else (600.0, 7)  # long enough that the contact phase counts
    rows = []
    for scenario in ("policy_static", "policy_dynamic", "policy_static_thesis"):
        with tempfile.TemporaryDirectory() as tmp:  # the timers only time: both write the same log
            logs = [Path(tmp) / "quiet.csv", Path(tmp) / "box2d.csv"]
            for log, exe in zip(logs, (None, other)):
                run_exe(scenario, "--duration", 60, "--log", log, exe=exe)
            if logs[0].read_bytes() != logs[1].read_bytes():
                raise SystemExit(f"bench_loop: {scenario}: the two executables wrote different logs")
        ours, theirs = [], []
        for block in range(blocks):
            pair = [(ours, None), (theirs, other)]
            for out, exe in (pair if block % 2 == 0 else reversed(pair)):
                out.append(exe_us_per_tick(seconds, scenario, exe))
        name = f"full control tick, {scenario}, rapidadapt-run: quiet b2Timer against Box2D's own"
        rows.append(row(name, "rapidadapt-run (quiet b2Timer)", "us", ours, ratio_to_ours=1.0, target="<= 4 us (>= 250,000 ticks/s)",
                        meets_target=median(ours) <= 4.0,
                        note=f"{1e6 / median(ours):,.0f} ticks/s; {seconds:g} s simulated on both sides"))
        rows.append(row(name, "rapidadapt-run with Box2D's step timers", "us", theirs,
                        ratio_to_ours=median(t / o for t, o in zip(theirs, ours)),
                        note="b2Timer reads gettimeofday around every phase of each of the 3 Steps per tick; same log, ratio pair by pair"))
    return rows


def loop_us_per_tick(seconds: float) -> float:
    loop = ra.scenario("policy_static_thesis", duration_s=seconds)
    start = time.perf_counter()
    log = loop.run(seconds, progress=False)
    return 1e6 * (time.perf_counter() - start) / log["time"].size


def plain_python_loop(seconds: float, record=None) -> float:
    """The same tick written in Python over our World, teacher and learner (no ControlLoop); µs per
    tick. `record`, a list, gets (pose before the tick, in contact after it) per tick (untimed use)."""
    world = ra.World("static_obstacle", seed=1, config=ra.WorldConfig(speed=0.3, turn_rate_deg=45))
    teacher = ra.PolicyTeacher([(0, "avoid"), (1200, "approach")], seed=1)
    learner = ra.PolicyLearner(3, [2] * 8)
    ticks = int(round(seconds * 20))
    start = time.perf_counter()
    for _ in range(ticks):
        if record is not None:
            record.append(world.pose())
        states = world.states()
        command = teacher.command(world.time, world)
        if command is not None:
            learner.observe(states, command)
        belief = learner.posterior(states)
        world.apply(command if command is not None else int(belief.argmax()))
        world.advance(0.05)
        if record is not None:
            record[-1] = (record[-1], bool(world.in_contact))
        if teacher.episode_over(world.time, world):
            world.restart()
    return 1e6 * (time.perf_counter() - start) / ticks


def plain_python_us_per_tick(seconds: float) -> float:
    return plain_python_loop(seconds)


def same_run(seconds: float) -> tuple[float, float]:
    """The plain loop against ControlLoop.run over the same duration: largest pose difference (m or
    rad, per tick) and the share of ticks on which the robot is in contact."""
    import numpy as np

    record = []
    plain_python_loop(seconds, record)
    log = ra.scenario("policy_static_thesis", duration_s=seconds).run(seconds, progress=False)
    ours = np.asarray(log["pose"], dtype=float)
    theirs = np.asarray([pose for pose, _ in record], dtype=float)
    if ours.shape != theirs.shape:
        raise SystemExit(f"plain Python loop ran {len(theirs)} ticks, ControlLoop.run {len(ours)}")
    diff = np.abs(ours - theirs)
    diff[:, 2] = np.abs(np.angle(np.exp(1j * (ours[:, 2] - theirs[:, 2]))))
    return float(diff.max()), sum(c for _, c in record) / len(record)


def tick_rows(quick: bool) -> list[dict]:
    seconds, blocks = (30.0, 3) if quick else (600.0, 7)
    sides = [("exe", exe_us_per_tick), ("loop", loop_us_per_tick), ("plain", plain_python_us_per_tick)]
    times = {name: [] for name, _ in sides}
    for block in range(blocks):
        for name, fn in (sides if block % 2 == 0 else reversed(sides)):
            times[name].append(fn(seconds))  # every side the same simulated duration
    exe, loop, plain = times["exe"], times["loop"], times["plain"]
    exe_median = median(exe)
    difference, contact = same_run(seconds)
    if difference > 1e-9:
        raise SystemExit(f"plain Python loop left ControlLoop.run's trajectory (max pose difference {difference:.3g})")
    name = "full control tick, policy_static_thesis (world + learning + inference + log)"
    work = f"{seconds:g} s simulated ({int(round(seconds * 20))} ticks) on every side"
    return [
        row(name, "rapidadapt-run (C++)", "us", exe, ratio_to_ours=1.0, target="<= 5 us (>= 200,000 ticks/s)",
            meets_target=exe_median <= 5.0, note=f"{1e6 / exe_median:,.0f} ticks/s; {work}"),
        row(name, "ControlLoop.run from Python", "us", loop,
            ratio_to_ours=median(l / e for l, e in zip(loop, exe))),
        row(name, "plain Python loop over World/teacher/learner", "us", plain,
            ratio_to_ours=median(p / e for p, e in zip(plain, exe)),
            note=f"what a user writes without ControlLoop (no log); the same trajectory as ControlLoop.run "
                 f"(max pose difference {difference:.1g}); robot in contact on {100 * contact:.0f} % of the ticks; "
                 f"ratio pair by pair"),
    ]


def lateness_rows(quick: bool) -> list[dict]:
    """Realtime lateness at 20 and 200 Hz, at normal priority and with --priority 10 (SCHED_FIFO,
    memory locked). Each beside its baseline, which tells the machine's share from the tick's: a
    loop that paces exactly as realtime pacing does and runs no tick (_bench.time_idle_pacing), at
    the same rate and priority. Both sides run in interleaved blocks (the order reversed every
    other block), so that a busy spell of the machine reaches both; per block one p50, p99 and max
    each, reported as median [min, max] over the blocks."""
    rows = []
    duration, blocks = (1.0, 1) if quick else (20.0, 3)
    for rate in (20, 200):
        for label, priority in (("normal priority", 0), ("--priority 10", 10)):
            extra = ("--priority", "10") if priority else ()
            ours, idle, overruns, refused = [], [], 0, False

            def run_ours():
                nonlocal overruns, refused
                proc = subprocess.run([executable(), "policy_static", "--pacing", "realtime", "--rate", str(rate),
                                       "--duration", str(duration), "--no-progress", "--json", *extra],
                                      capture_output=True, text=True, check=True)
                summary = json.loads(proc.stdout)
                overruns += summary["lateness_us"]["overruns"]
                refused = refused or (priority > 0 and "not permitted" in proc.stderr)
                ours.append(summary["lateness_us"])

            def run_idle():
                nonlocal refused
                late = _bench.time_idle_pacing(float(rate), duration, SPIN_US, priority)
                refused = refused or (priority > 0 and not late["realtime"])
                idle.append(late)

            for block in range(blocks):
                for side in ((run_ours, run_idle) if block % 2 == 0 else (run_idle, run_ours)):
                    side()
            name = f"realtime lateness at {rate} Hz, {label} ({blocks} x {duration:g} s, interleaved)"
            ticks = int(round(rate * duration))
            note = f"{overruns} overruns; {ticks} ticks a block"
            idle_note = f"empty ticks, paced as rapidadapt-run paces (sleep to {SPIN_US:g} us before, then spin); ratio pair by pair"
            if refused:
                note += "; SCHED_FIFO not permitted here: ran at normal priority"
            for q in ("p50", "p99", "max"):
                mine, theirs = [b[q] for b in ours], [b[q] for b in idle]
                target = dict(target="<= 100 us", meets_target=median(mine) <= 100.0) if q == "p99" else {}
                rows.append(row(name, f"rapidadapt-run policy_static, {q}", "us", mine, ratio_to_ours=1.0,
                                note=note if q == "p99" else "", **target))
                rows.append(row(name, f"idle pacing loop (no tick), {q}", "us", theirs,
                                ratio_to_ours=median([ratio(t, o) for t, o in zip(theirs, mine) if ratio(t, o) is not None] or [float("nan")]),
                                note=idle_note if q == "p99" else ""))
    return rows


def main() -> int:
    args = parse_args(__doc__.splitlines()[0])
    write_rows(tick_rows(args.quick) + timer_rows(args.quick) + lateness_rows(args.quick), args.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
