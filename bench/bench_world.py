"""World tick benchmark: 8 ray casts + one 20 Hz control period of physics (3 sub-steps of 1/60 s by default).

Three sides drive the same run in static_obstacle, in two drives:
  pattern the robot 40 ticks forward then 20 turning left, over and over (from the arena's start it
          stays clear of the walls: the note gives the share of ticks in contact);
  contact forward every tick after it has run into a wall: it pushes against the wall (in contact
          on every timed tick, checked), so Box2D's contact solver runs every sub-step.
Sides:
  cpp     ours, timed inside C++ (rapidadapt._bench.time_world_ticks): no Python in the figure
  python  ours from Python: world.apply(b); world.advance(0.05); world.ranges()
  pybox2d the same world built in pybox2d (PyPI "box2d"): edges, a bullet box body, velocity set
          before each sub-step, 8 RayCast calls through one callback object (created once, reset
          before each ray) that skips the robot
Each block times every side, the order reversed every other block; ratios are taken pair by pair
within a block, and the median over blocks is reported (min..max in brackets).

    python3 bench/bench_world.py            # full run
    python3 bench/bench_world.py --quick    # a few blocks, for the test suite
    python3 bench/bench_world.py --substep 0.05   # one physics step per tick
"""
from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from protocol import row, write_rows  # noqa: E402
import rapidadapt as ra
from rapidadapt import _bench

DT = 0.05
ARENA = "static_obstacle"
CONFIG = ra.WorldConfig()  # --substep changes it for every side


def pattern(k: int) -> int:
    return 0 if k % 60 < 40 else 1


def forward(k: int) -> int:
    return 0


# drive -> (behavior of tick k, the C++ loop's `behavior` argument, warm-up ticks). The contact
# warm-up drives forward until the robot has run into a wall (tick ~570 from the arena's start).
DRIVES = {"pattern": (pattern, -1, 200), "contact": (forward, 0, 800)}


def time_cpp(drive: str, ticks: int) -> float:
    _, behavior, warmup = DRIVES[drive]
    world = ra.World(ARENA, config=CONFIG)
    _bench.time_world_ticks(world, warmup, DT, behavior)  # warm-up: Box2D fills its pools
    return _bench.time_world_ticks(world, ticks, DT, behavior) / 1e3


def time_python(drive: str, ticks: int) -> float:
    fn, _, warmup = DRIVES[drive]
    world = ra.World(ARENA, config=CONFIG)
    apply, advance, ranges = world.apply, world.advance, world.ranges
    for k in range(warmup):  # warm-up (the first ranges() also imports numpy's C API)
        apply(fn(k))
        advance(DT)
        ranges()
    start = time.perf_counter_ns()
    for k in range(ticks):
        apply(fn(k))
        advance(DT)
        ranges()
    return (time.perf_counter_ns() - start) / ticks / 1e3


def contact_fraction(drive: str, ticks: int) -> float:
    """Share of the timed ticks (after the warm-up) on which our robot touches something."""
    fn, _, warmup = DRIVES[drive]
    world = ra.World(ARENA, config=CONFIG)
    touching = 0
    for k in range(warmup + ticks):
        world.apply(fn(k))
        world.advance(DT)
        touching += k >= warmup and bool(world.in_contact)
    return touching / ticks


class PyBox2DWorld:
    """The same robot world in pybox2d, as a user of that library would write it."""

    def __init__(self, Box2D):
        arena = ra.Arena.find(ARENA)
        cfg = CONFIG
        self.speed, self.omega = cfg.speed, math.radians(cfg.turn_rate_deg)
        self.world = Box2D.b2World(gravity=(0, 0))
        walls = self.world.CreateStaticBody()
        for x1, y1, x2, y2 in arena.static_segments():
            walls.CreateEdgeFixture(vertices=[(x1, y1), (x2, y2)])
        x, y, th = arena.start
        self.robot = self.world.CreateDynamicBody(position=(x, y), angle=th, bullet=True)
        self.robot.CreatePolygonFixture(box=(cfg.length / 2, cfg.width / 2), density=1.0, friction=0.0)
        layout = cfg.sensors
        self.mounts = [(px, py, math.radians(a)) for (px, py), a in zip(layout.positions, layout.angles_deg)]
        self.max_range = layout.max_range
        robot = self.robot

        class Nearest(Box2D.b2RayCastCallback):
            def __init__(self):
                super().__init__()
                self.fraction = 1.0

            def ReportFixture(self, fixture, point, normal, fraction):
                if fixture.body == robot:
                    return -1.0
                self.fraction = fraction
                return fraction

        self.callback = Nearest()  # one callback object for every ray, reset before each
        self.ranges = [self.max_range] * len(self.mounts)
        self.steps = max(1, math.ceil(DT / cfg.substep - 1e-9))

    def tick(self, behavior: int) -> None:
        v, w = (self.speed, 0.0) if behavior == 0 else (0.0, self.omega)
        body, world, h = self.robot, self.world, DT / self.steps
        for _ in range(self.steps):
            a = body.angle
            body.linearVelocity = (v * math.cos(a), v * math.sin(a))
            body.angularVelocity = w
            world.Step(h, 8, 3)
        px, py = body.position
        a = body.angle
        c, s = math.cos(a), math.sin(a)
        cb, reach, ranges = self.callback, self.max_range, self.ranges
        for i, (mx, my, ma) in enumerate(self.mounts):
            ox, oy = px + c * mx - s * my, py + s * mx + c * my
            dx, dy = math.cos(a + ma), math.sin(a + ma)
            cb.fraction = 1.0
            world.RayCast(cb, (ox, oy), (ox + reach * dx, oy + reach * dy))
            ranges[i] = cb.fraction * reach

    def in_contact(self) -> bool:
        return any(edge.contact.touching for edge in self.robot.contacts)


def time_pybox2d(Box2D, drive: str, ticks: int) -> float:
    fn, _, warmup = DRIVES[drive]
    w = PyBox2DWorld(Box2D)
    for k in range(warmup):
        w.tick(fn(k))
    start = time.perf_counter_ns()
    for k in range(ticks):
        w.tick(fn(k))
    return (time.perf_counter_ns() - start) / ticks / 1e3


def check_same_run(Box2D, drive: str, ticks: int) -> tuple[float, float]:
    """Largest difference of the ranges between ours and pybox2d over the warm-up and `ticks` timed
    ticks of a drive (they drive alike), and pybox2d's share of timed ticks in contact."""
    fn, _, warmup = DRIVES[drive]
    ours, theirs = ra.World(ARENA, config=CONFIG), PyBox2DWorld(Box2D)
    worst, touching = 0.0, 0
    for k in range(warmup + ticks):
        ours.apply(fn(k))
        ours.advance(DT)
        theirs.tick(fn(k))
        worst = max(worst, max(abs(a - b) for a, b in zip(ours.ranges(), theirs.ranges)))
        touching += k >= warmup and theirs.in_contact()
    return worst, touching / ticks


def measure(Box2D, drive: str, blocks: int, ticks: int, box_ticks: int) -> dict:
    """Interleaved blocks: every side once per block, the order reversed every other block."""
    sides = [("cpp", lambda: time_cpp(drive, ticks)), ("python", lambda: time_python(drive, ticks))]
    if Box2D is not None:
        sides.append(("pybox2d", lambda: time_pybox2d(Box2D, drive, box_ticks)))
    times = {name: [] for name, _ in sides}
    for block in range(blocks):
        for name, fn in (sides if block % 2 == 0 else reversed(sides)):
            times[name].append(fn())
    out = {"times": times, "contact": contact_fraction(drive, ticks)}
    if Box2D is not None:
        out["ratio_cpp"] = [b / c for b, c in zip(times["pybox2d"], times["cpp"])]
        out["ratio_py"] = [b / p for b, p in zip(times["pybox2d"], times["python"])]
        out["range_difference"], out["pybox2d_contact"] = check_same_run(Box2D, drive, min(box_ticks, 2000))
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="3 short blocks (for tests)")
    parser.add_argument("--blocks", type=int, default=9)
    parser.add_argument("--ticks", type=int, default=20000, help="ticks per side per block (C++ and Python)")
    parser.add_argument("--substep", type=float, default=CONFIG.substep,
                        help="physics sub-step in seconds (default 1/60: 3 sub-steps per 20 Hz tick)")
    parser.add_argument("--json", type=Path, required=True, help="where to write the protocol rows")
    args = parser.parse_args(argv)
    CONFIG.substep = args.substep
    steps = max(1, math.ceil(DT / args.substep - 1e-9))
    blocks, ticks = (3, 2000) if args.quick else (args.blocks, args.ticks)
    try:
        import Box2D  # pybox2d
    except ImportError:
        Box2D = None
    box_ticks = max(200, ticks // 10)  # pybox2d is slower; fewer ticks keep blocks balanced in time
    tick = f"8 ray casts + 1/20 s of physics ({steps} sub-steps)"
    version = getattr(Box2D, "__version__", "?") if Box2D is not None else None
    rows = []
    for drive in DRIVES:
        rows += protocol_rows(drive, tick, version, measure(Box2D, drive, blocks, ticks, box_ticks))
    write_rows(rows, args.json)
    return 0


def protocol_rows(drive: str, tick: str, version, m: dict) -> list[dict]:
    """The bench/README.md protocol: one table per drive, ours (C++, Python) against pybox2d, plus
    the check that both engines ran the same world."""
    cpp, py = m["times"]["cpp"], m["times"]["python"]
    where = "" if drive == "pattern" else ", robot pushing against a wall"
    name = f"world tick ({tick}){where}"
    contact = f"robot in contact on {100 * m['contact']:.0f} % of the timed ticks"
    ours = row(name, "rapidadapt (C++ loop)", "us", cpp, ratio_to_ours=1.0, target="<= 5 us",
               meets_target=statistics.median(cpp) <= 5.0, note=contact)
    rows = [ours, row(name, "rapidadapt (Python calls)", "us", py,
                      ratio_to_ours=statistics.median(p / c for p, c in zip(py, cpp)),
                      note="ratio measured pair by pair within each block")]
    if version is not None:
        ratio = statistics.median(m["ratio_cpp"])
        rows.append(row(name, f"pybox2d {version} (Python)", "us", m["times"]["pybox2d"], ratio_to_ours=ratio,
                        target=">= 2x ours", meets_target=ratio >= 2.0,
                        note=f"one ray-cast callback reused; {statistics.median(m['ratio_py']):.2f}x ours from "
                             f"Python; ratio measured pair by pair within each block; pybox2d's robot in contact on "
                             f"{100 * m['pybox2d_contact']:.0f} % of the checked ticks"))
        rows.append(row(f"world tick: same run on both engines{where}", "largest range difference", "m",
                        [m["range_difference"]], target="< 1 mm", meets_target=m["range_difference"] < 1e-3))
    else:
        rows.append(row(name, "pybox2d", "us", [float("nan")], note="pybox2d not installed (pip install box2d)"))
    return rows


if __name__ == "__main__":
    sys.exit(main())
