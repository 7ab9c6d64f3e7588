"""Measures the teaching window's input-to-tick latency: a thread posts key presses and releases at
random moments, each stamped with its send time, while the real session runs in realtime; the
latency of an event is the start of the tick that uses it minus its send time.

    python -m rapidadapt.teach.latency [--scenario policy_static] [--seconds 30] [--rate HZ] [--seed 1]

Without a display it uses SDL's dummy video driver (the drawing is still done)."""
from __future__ import annotations

import argparse
import os
import random
import threading
import time

from ..experiments import runs


def measure(scenario: str = "policy_static", seconds: float = 30.0, rate_hz: float | None = None,
            seed: int = 1) -> dict:
    from .inputs import InputState
    from .session import Session
    from . import window as tw

    if not tw.has_display():
        os.environ["SDL_VIDEODRIVER"] = "dummy"
    pygame = tw.load_pygame()
    spec = runs.with_overrides(runs.load_spec(scenario), duration_s=seconds, rate_hz=rate_hz)
    session = Session(spec)
    window = tw.Window(pygame, session, "rapidadapt teach: latency probe")
    done = threading.Event()
    rng = random.Random(seed)
    keys = [pygame.K_UP, pygame.K_LEFT, pygame.K_RIGHT]

    def poster() -> None:
        held = None
        while not done.wait(rng.uniform(0.05, 0.4)):
            if held is None:
                held = rng.choice(keys)
                pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=held, sent=time.perf_counter()))
            else:
                pygame.event.post(pygame.event.Event(pygame.KEYUP, key=held, sent=time.perf_counter()))
                held = None

    thread = threading.Thread(target=poster, daemon=True)
    thread.start()
    try:
        status, meter = tw.interactive(window, session, InputState(session.behaviors))
    finally:
        done.set()
        thread.join()
        window.close()
    return {**meter.stats(session.period), "period_ms": session.period * 1e3, "ticks": session.ticks,
            "late_ticks": status.overruns, "driver": os.environ.get("SDL_VIDEODRIVER", "default")}


def main() -> None:
    p = argparse.ArgumentParser(prog="python -m rapidadapt.teach.latency", description=__doc__.split("\n\n")[0])
    p.add_argument("--scenario", default="policy_static")
    p.add_argument("--seconds", type=float, default=30.0)
    p.add_argument("--rate", type=float, default=None)
    p.add_argument("--seed", type=int, default=1)
    a = p.parse_args()
    r = measure(a.scenario, a.seconds, a.rate, a.seed)
    print(f"{r['events']} input events over {r['ticks']} ticks at {1e3 / r['period_ms']:g} Hz "
          f"(SDL video driver {r['driver']}, {r['late_ticks']} late ticks)")
    print(f"input->tick latency p50 {r['p50_ms']:.2f} ms ({r['p50_periods']:.2f} periods), "
          f"p99 {r['p99_ms']:.2f} ms ({r['p99_periods']:.2f} periods), max {r['max_ms']:.2f} ms; target p99 <= 1.5 periods")


if __name__ == "__main__":
    main()
