"""World tick benchmark: 8 ray casts + one 20 Hz control period of physics (3 sub-steps of 1/60 s by default).

Three sides drive the same run (static_obstacle, the robot 40 ticks forward then 20 turning left,
over and over; it meets walls and the obstacle):
  cpp     ours, timed inside C++ (rapidadapt._bench.time_world_ticks): no Python in the figure
  python  ours from Python: world.apply(b); world.advance(0.05); world.ranges()
  pybox2d the same world built in pybox2d (PyPI "box2d"): edges, a bullet box body, velocity set
          before each sub-step, 8 RayCast calls with a callback that skips the robot
Each block times every side for the same number of ticks, in turn; ratios are taken pair by pair
within a block, and the median over blocks is reported (min..max in brackets).

    python3 bench/bench_world.py            # full run
    python3 bench/bench_world.py --quick    # a few blocks, for the test suite
    python3 bench/bench_world.py --substep 0.05   # one physics step per tick
"""
from __future__ import annotations

import argparse
import json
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


def time_cpp(ticks: int) -> float:
    world = ra.World(ARENA, config=CONFIG)
    _bench.time_world_ticks(world, 200, DT)  # warm-up: Box2D fills its pools
    return _bench.time_world_ticks(world, ticks, DT) / 1e3


def time_python(ticks: int) -> float:
    world = ra.World(ARENA, config=CONFIG)
    apply, advance, ranges = world.apply, world.advance, world.ranges
    for k in range(200):  # warm-up (the first ranges() also imports numpy's C API)
        apply(pattern(k))
        advance(DT)
        ranges()
    start = time.perf_counter_ns()
    for k in range(ticks):
        apply(pattern(k))
        advance(DT)
        ranges()
    return (time.perf_counter_ns() - start) / ticks / 1e3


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

        self.callback_type = Nearest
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
        for i, (mx, my, ma) in enumerate(self.mounts):
            ox, oy = px + c * mx - s * my, py + s * mx + c * my
            dx, dy = math.cos(a + ma), math.sin(a + ma)
            cb = self.callback_type()
            world.RayCast(cb, (ox, oy), (ox + self.max_range * dx, oy + self.max_range * dy))
            self.ranges[i] = cb.fraction * self.max_range


def time_pybox2d(Box2D, ticks: int) -> float:
    w = PyBox2DWorld(Box2D)
    for k in range(200):
        w.tick(pattern(k))
    start = time.perf_counter_ns()
    for k in range(ticks):
        w.tick(pattern(k))
    return (time.perf_counter_ns() - start) / ticks / 1e3


def check_same_run(Box2D, ticks: int = 400) -> float:
    """Largest difference of the ranges between ours and pybox2d over a run (they drive alike)."""
    ours, theirs = ra.World(ARENA, config=CONFIG), PyBox2DWorld(Box2D)
    worst = 0.0
    for k in range(ticks):
        ours.apply(pattern(k))
        ours.advance(DT)
        theirs.tick(pattern(k))
        worst = max(worst, max(abs(a - b) for a, b in zip(ours.ranges(), theirs.ranges)))
    return worst


def summary(values):
    return {"median": statistics.median(values), "min": min(values), "max": max(values)}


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

    cpp, py, box, ratio_cpp, ratio_py = [], [], [], [], []
    for _ in range(blocks):
        c = time_cpp(ticks)
        p = time_python(ticks)
        cpp.append(c)
        py.append(p)
        if Box2D is not None:
            b = time_pybox2d(Box2D, box_ticks)
            box.append(b)
            ratio_cpp.append(b / c)
            ratio_py.append(b / p)

    result = {
        "tick": f"8 ray casts + 1/20 s of physics ({steps} sub-steps)",
        "blocks": blocks,
        "ticks_per_block": {"cpp": ticks, "python": ticks, "pybox2d": box_ticks if Box2D else 0},
        "us_per_tick": {"cpp": summary(cpp), "python": summary(py)},
    }
    if Box2D is not None:
        result["us_per_tick"]["pybox2d"] = summary(box)
        result["pybox2d_over_ours"] = {"cpp": summary(ratio_cpp), "python": summary(ratio_py)}
        result["max_range_difference_m"] = check_same_run(Box2D)
        result["pybox2d_version"] = getattr(Box2D, "__version__", "?")
    write_rows(protocol_rows(result, cpp, py, box), args.json)
    return 0


def protocol_rows(result, cpp, py, box) -> list[dict]:
    """The bench/README.md protocol: one table, ours (C++, Python) against pybox2d, plus the check
    that both engines ran the same world."""
    name = f"world tick ({result['tick']})"
    ours = row(name, "rapidadapt (C++ loop)", "us", cpp, ratio_to_ours=1.0, target="<= 5 us",
               meets_target=result["us_per_tick"]["cpp"]["median"] <= 5.0)
    rows = [ours, row(name, "rapidadapt (Python calls)", "us", py,
                      ratio_to_ours=result["us_per_tick"]["python"]["median"] / result["us_per_tick"]["cpp"]["median"])]
    if box:
        ratio = result["pybox2d_over_ours"]["cpp"]["median"]
        rows.append(row(name, f"pybox2d {result['pybox2d_version']} (Python)", "us", box, ratio_to_ours=ratio,
                        target=">= 2x ours", meets_target=ratio >= 2.0,
                        note="ratio measured pair by pair within each block"))
        rows.append(row("world tick: same run on both engines", "largest range difference", "m",
                        [result["max_range_difference_m"]], target="< 1 mm",
                        meets_target=result["max_range_difference_m"] < 1e-3))
    else:
        rows.append(row(name, "pybox2d", "us", [float("nan")], note="pybox2d not installed (pip install box2d)"))
    return rows


if __name__ == "__main__":
    sys.exit(main())
