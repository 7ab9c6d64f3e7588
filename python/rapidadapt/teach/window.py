"""The teaching window (pygame): the arena as World.render() draws it (walls, obstacles where they
are now, the robot, its rays red near / green far, the trail) and a panel with Bel(B), the last
datum kept or discarded, the store sizes, the mode, the time and the input-to-tick latency. When the
session asks (`--ask`), a request shows as a banner with its reason and a frame around the arena,
and a Chime sounds at the start of each request.

interactive() is the realtime loop: it polls input about every millisecond while it waits for the
next tick's deadline (start + k * period), runs the tick with what is held at that moment, and
draws (at most about 60 frames a second)."""
from __future__ import annotations

import os
import sys
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np

from ..experiments import runs
from .inputs import FORWARD, LEFT, RIGHT, InputState, LatencyMeter
from .session import InputRow, Session

PANEL_W = 340
ARENA_MAX = 640  # pixels: the arena image fits in ARENA_MAX x ARENA_MAX
FRAME_S = 1.0 / 60.0
POLL_S = 0.001

KEYS_HELP = ("arrows / WASD: forward, left, right (held = teaching)", "1-9: behavior 1-9   nothing held: the robot drives",
             "Space: pause   R: restart episode   Q / Esc: end")


def load_pygame() -> Any:
    """pygame, or a ValueError (exit 2) saying how to install it."""
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    try:
        import pygame
    except ImportError:
        raise ValueError("teach needs pygame, which is not installed: pip install 'rapidadapt[teach]' "
                         "(or pip install 'pygame>=2.5'); --replay with --headless works without it") from None
    return pygame


def has_display() -> bool:
    """False where SDL can have no window: Linux without DISPLAY / WAYLAND_DISPLAY (unless SDL's
    video driver is chosen, e.g. SDL_VIDEODRIVER=dummy)."""
    if os.environ.get("SDL_VIDEODRIVER"):
        return True
    if sys.platform.startswith("linux"):
        return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    return True


NO_DISPLAY = ("no display to open the window on (DISPLAY and WAYLAND_DISPLAY are not set): run it on a desktop, "
              "or replay a recorded session with --replay inputs.csv --headless")


def key_map(pygame: Any) -> dict[int, int]:
    m = {pygame.K_UP: FORWARD, pygame.K_w: FORWARD, pygame.K_LEFT: LEFT, pygame.K_a: LEFT,
         pygame.K_RIGHT: RIGHT, pygame.K_d: RIGHT}
    for k in range(9):
        m[getattr(pygame, f"K_{k + 1}")] = k
    return m


def behavior_label(b: int) -> str:
    return runs.behavior_name(b)


# What the robot says when it asks (design.md §4.12's reasons, as the log's ask_reason numbers them).
REQUEST_TEXT = {1: "I was not taught this situation: show me", 2: "I am not sure what you want here: show me",
                3: "you corrected me here just now: show me again"}
REQUEST_COLOR = (255, 150, 40)


class Chime:
    """The sound of a request: a short rising two-tone chime through pygame.mixer, or the terminal
    bell where there is no audio device. `how` says which (the session's summary records it)."""

    def __init__(self, pygame: Any, seconds: float = 0.25) -> None:
        self.sound = None
        try:
            pygame.mixer.init()
            rate, size, channels = pygame.mixer.get_init()
            n = int(rate * seconds)
            t = np.arange(n) / rate
            tone = np.where(t < seconds / 2, np.sin(2 * np.pi * 880 * t), np.sin(2 * np.pi * 1320 * t))
            envelope = np.minimum(1.0, np.minimum(t, seconds - t) / 0.01)  # 10 ms ramps: no clicks
            wave = (0.4 * 32767 * tone * envelope).astype(np.int16)
            if size > 0:  # the mixer's format is unsigned: shift to the midpoint
                wave = (wave.astype(np.int32) + 32768).astype(np.uint16)
            self.sound = pygame.sndarray.make_sound(np.ascontiguousarray(np.repeat(wave[:, None], channels, axis=1)))
            self.how = "chime"
        except (pygame.error, ValueError, TypeError) as e:  # no audio device, or a mixer format numpy cannot fill
            self.how = f"terminal bell (no audio: {e})"
        self.rings = 0

    def ring(self) -> None:
        self.rings += 1
        if self.sound is not None:
            self.sound.play()
        else:
            sys.stderr.write("\a")
            sys.stderr.flush()


@dataclass
class Status:
    """What the panel shows besides the learner: mode, pacing, latency."""
    paused: bool = False
    replay: bool = False
    overruns: int = 0
    latency: dict = field(default_factory=dict)
    last_latency_ms: float | None = None
    message: str = ""
    requests: int = 0  # requests so far (runs of ticks on which the robot asked)


class Window:
    def __init__(self, pygame: Any, session: Session, title: str) -> None:
        self.pg = pygame
        self.session = session
        try:
            pygame.display.init()
            pygame.font.init()
        except pygame.error as e:
            raise ValueError(f"cannot open the window ({e}): {NO_DISPLAY}") from None
        x0, y0, x1, y1 = session.world.arena.bounds
        self.scale = float(min(ARENA_MAX / max(x1 - x0, 1e-6), ARENA_MAX / max(y1 - y0, 1e-6), 120.0))
        h, w, _ = session.world.render(scale=self.scale).shape
        self.arena_size = (w, h)
        size = (w + PANEL_W, max(h, 560))
        try:
            self.surface = pygame.display.set_mode(size)
        except pygame.error as e:
            raise ValueError(f"cannot open the window ({e}): {NO_DISPLAY}") from None
        pygame.display.set_caption(title)
        self.font = pygame.font.Font(None, 20)
        self.big = pygame.font.Font(None, 28)
        self.small = pygame.font.Font(None, 17)
        self.joysticks: list = []
        try:
            pygame.joystick.init()
            self.joysticks = [pygame.joystick.Joystick(i) for i in range(pygame.joystick.get_count())]
        except pygame.error:
            pass
        self.last_datum: dict | None = None  # the last tick that taught something
        self._texts: dict = {}
        self.draw_s = 0.005  # running estimate of one frame's drawing time

    def add_joystick(self, index: int) -> None:
        try:
            self.joysticks.append(self.pg.joystick.Joystick(index))
        except self.pg.error:
            pass

    def note(self, row: dict) -> None:
        if bool(row["teaching"][0]):
            self.last_datum = {k: np.asarray(v)[0] for k, v in row.items()}

    # --- drawing ---------------------------------------------------------------------------

    def _px(self, x: float, y: float) -> tuple[int, int]:
        """World metres -> window pixels, as World.render maps them (margin 8, y up)."""
        x0, _, _, y1 = self.session.world.arena.bounds
        return int(round(8 + (x - x0) * self.scale)), int(round(8 + (y1 - y) * self.scale))

    def _draw_robot(self) -> None:
        """The eight rays, 2 px wide, red where the sensor reads near (state 0), green far, with a
        dot where a ray hits; then the robot over them (outlined red while touching something)."""
        pg, world = self.pg, self.session.world
        rays, ranges, states = world.rays(), world.ranges(), world.states()
        max_range = world.config.sensors.max_range
        for (ox, oy, dx, dy), r, st in zip(rays, ranges, states):
            color = (220, 50, 50) if st == 0 else (40, 160, 70)
            end = self._px(ox + r * dx, oy + r * dy)
            pg.draw.line(self.surface, color, self._px(ox, oy), end, 2)
            if r < max_range:
                pg.draw.circle(self.surface, color, end, 3)
        body = [self._px(x, y) for x, y in world.footprint()]
        pg.draw.polygon(self.surface, (40, 80, 200), body)
        pg.draw.polygon(self.surface, (220, 50, 50) if world.in_contact else (20, 40, 120), body, 2)
        x, y, theta = world.pose()
        pg.draw.line(self.surface, (240, 240, 255), self._px(x, y),
                     self._px(x + 0.3 * np.cos(theta), y + 0.3 * np.sin(theta)), 2)

    def _text(self, s: str, x: int, y: int, font: Any = None, color=(230, 230, 230)) -> int:
        key = (s, id(font or self.font), color)
        img = self._texts.get(key)
        if img is None:  # rendered text is cached: most lines repeat from frame to frame
            if len(self._texts) > 512:
                self._texts.clear()
            img = self._texts[key] = (font or self.font).render(s, True, color)
        self.surface.blit(img, (x, y))
        return y + img.get_height() + 3

    def draw(self, row: dict | None, status: Status) -> None:
        start = time.perf_counter()
        self._draw(row, status)
        self.draw_s = 0.8 * self.draw_s + 0.2 * (time.perf_counter() - start)

    def _draw(self, row: dict | None, status: Status) -> None:
        pg, s = self.pg, self.session
        image = np.ascontiguousarray(s.world.render(scale=self.scale, rays=False))
        h, w, _ = image.shape
        self.surface.fill((28, 30, 36))
        self.surface.blit(pg.image.frombuffer(image.tobytes(), (w, h), "RGB"), (0, 0))
        self._draw_robot()
        asking = row is not None and "asked" in row and bool(row["asked"][0])
        if asking:
            pg.draw.rect(self.surface, REQUEST_COLOR, (0, 0, w, h), 5)
        x, y = w + 14, 10
        name = s.spec.get("name", "")
        y = self._text(f"{name}: {runs.rule_label(s.spec['learner']['rule'])}", x, y, self.font, (180, 190, 210))
        teaching = row is not None and bool(row["teaching"][0])
        if status.paused:
            mode, color = "PAUSED", (240, 200, 60)
        elif teaching:
            mode, color = f"TEACHING: {behavior_label(int(row['demonstrated'][0]))}", (90, 200, 255)
        elif row is not None:
            mode, color = f"ROBOT: {behavior_label(int(row['action'][0]))}", (120, 230, 120)
        else:
            mode, color = "ready (hold a key to teach)", (200, 200, 200)
        if status.replay:
            mode += "  (replay)"
        y = self._text(mode, x, y + 4, self.big, color)
        if asking:
            y = self._text("ROBOT ASKS FOR HELP", x, y + 2, self.big, REQUEST_COLOR)
            y = self._text(REQUEST_TEXT.get(int(row["ask_reason"][0]), "show me"), x, y, self.font, REQUEST_COLOR)
        if s.ask_rule is not None:
            y = self._text(f"requests so far: {status.requests}", x, y, self.small, (200, 170, 120))
        t = float(row["time"][0]) + s.period if row is not None else 0.0
        y = self._text(f"time {t:7.2f} s   tick {s.ticks}   {1 / s.period:g} Hz", x, y)
        # Bel(B)
        y = self._text("Bel(B | sensors)", x, y + 6, self.font, (180, 190, 210))
        belief = np.asarray(row["belief"][0]) if row is not None else np.full(s.behaviors, 1.0 / s.behaviors)
        best = int(np.argmax(belief))
        bar_w = PANEL_W - 120
        for j, p in enumerate(belief):
            label = behavior_label(j)
            self._text(label, x, y, self.font)
            pg.draw.rect(self.surface, (60, 64, 74), (x + 64, y + 1, bar_w, 14))
            pg.draw.rect(self.surface, (90, 200, 255) if j == best else (120, 130, 150),
                         (x + 64, y + 1, int(round(bar_w * float(p))), 14))
            self._text(f"{float(p):.2f}", x + 70 + bar_w, y, self.small)
            y += 19
        # last datum
        d = self.last_datum
        y += 6
        if d is None:
            y = self._text("last datum: none yet", x, y, self.font, (180, 190, 210))
        else:
            kept = bool(d["prior_kept"])
            verdict = "KEPT" if kept else "discarded"
            y = self._text(f"last datum: {behavior_label(int(d['demonstrated']))} at {float(d['time']):.2f} s",
                           x, y, self.font, (180, 190, 210))
            y = self._text(f"  prior P(B): {verdict}", x, y, self.font, (120, 230, 120) if kept else (230, 140, 120))
            if "kept" in d and np.size(d["kept"]) and s.spec["learner"]["kind"] in ("policy", "state"):
                ks = np.asarray(d["kept"], dtype=bool)
                cells = " ".join("K" if k else "." for k in ks)
                y = self._text(f"  sensors S1..S{ks.size}: {cells}  ({int(ks.sum())} kept)", x, y, self.small)
        # stores
        y = self._text("stores (data kept)", x, y + 6, self.font, (180, 190, 210))
        learner = s.learner
        if s.spec["learner"]["kind"] == "policy":
            y = self._text(f"  prior {len(learner.prior_store)}   all stores {learner.stored:g}", x, y, self.small)
            states = learner.sensor_states
            for d_ in range(max(states)):
                sizes = [len(learner.store(i, d_)) if d_ < states[i] else 0 for i in range(learner.sensors)]
                tag = "near" if d_ == 0 else "far " if d_ == 1 and max(states) == 2 else f"d{d_}  "
                y = self._text(f"  {tag} " + " ".join(f"{n:3d}" for n in sizes), x, y, self.small)
        elif s.spec["learner"]["kind"] == "state":
            y = self._text(f"  states held {learner.states_held} ({learner.fresh_states} in policy {learner.mode})", x, y, self.small)
            y = self._text(f"  all stores {learner.stored:g}   policy changes seen {len(learner.changes)}", x, y, self.small)
        else:
            counts = learner.counts()
            y = self._text(f"  {len(learner.store)} data: " + ", ".join(
                f"{behavior_label(j)} {c:g}" for j, c in enumerate(counts)), x, y, self.small)
        # latency
        lat = status.latency
        y += 6
        if lat.get("events"):
            last = f"last {status.last_latency_ms:.1f} ms   " if status.last_latency_ms is not None else ""
            y = self._text(f"input->tick latency ({lat['events']} events)", x, y, self.font, (180, 190, 210))
            y = self._text(f"  {last}p50 {lat['p50_ms']:.1f} ms  p99 {lat['p99_ms']:.1f} ms "
                           f"({lat['p99_periods']:.2f} periods)", x, y, self.small)
        else:
            y = self._text("input->tick latency: no input yet", x, y, self.font, (180, 190, 210))
        if status.overruns:
            y = self._text(f"  late ticks (skipped deadlines): {status.overruns}", x, y, self.small, (230, 140, 120))
        if status.message:
            y = self._text(status.message, x, y + 4, self.small, (240, 200, 60))
        y = max(y + 8, self.surface.get_height() - 3 * 18 - 8)
        for line in KEYS_HELP:
            y = self._text(line, x, y, self.small, (150, 155, 170))
        pg.display.flip()

    def save(self, path: Any) -> None:
        self.pg.image.save(self.surface, str(path))

    def close(self) -> None:
        self.pg.display.quit()


def interactive(window: Window, session: Session, inputs: InputState, *,
                replay: Sequence[InputRow] | None = None, replay_source: str = "inputs.csv",
                stop: Callable[[], bool] = lambda: False, on_tick: Callable[[int], None] | None = None,
                clock: Callable[[], float] = time.perf_counter, chime: Chime | None = None) -> tuple[Status, LatencyMeter]:
    """Runs the session in realtime until its duration, Q / Esc / the window closed, or stop().
    With `replay`, the recorded inputs drive it (keys other than Space and Q are ignored). When the
    session asks, `chime` (if given) rings on the first tick of each request.
    on_tick(k) is called after each tick (tests post key events from it)."""
    pg = window.pg
    keys = key_map(pg)
    status = Status(replay=replay is not None)
    meter = LatencyMeter()
    period = session.period
    row = None
    last_draw = -1.0
    quit_ = False
    asked_before = False

    def handle(ev: Any, now: float) -> None:
        nonlocal quit_
        when = float(getattr(ev, "sent", now))  # posted events may carry their send time
        if ev.type == pg.QUIT:
            quit_ = True
        elif ev.type == pg.KEYDOWN:
            if ev.key in (pg.K_q, pg.K_ESCAPE):
                quit_ = True
            elif ev.key == pg.K_SPACE:
                status.paused = not status.paused
                inputs.clear() if status.paused else None
            elif ev.key == pg.K_r and replay is None:
                session.restart()
            elif ev.key in keys and replay is None and not status.paused:
                if inputs.press(ev.key, keys[ev.key]):
                    meter.event(when)
        elif ev.type == pg.KEYUP and ev.key in keys and replay is None:
            if inputs.release(ev.key) and not status.paused:
                meter.event(when)
        elif ev.type == pg.JOYAXISMOTION and replay is None and ev.axis in (0, 1):
            joy = next((j for j in window.joysticks if j.get_instance_id() == ev.instance_id), None)
            if joy is not None and joy.get_numaxes() >= 2 and inputs.stick(joy.get_axis(0), joy.get_axis(1)):
                meter.event(when)
        elif ev.type == pg.JOYHATMOTION and replay is None:
            if inputs.hat(*ev.value):
                meter.event(when)
        elif ev.type == getattr(pg, "WINDOWFOCUSLOST", -1) and replay is None:
            before = inputs.current()  # a key held while the focus left would never come up
            inputs.clear()
            if before is not None and not status.paused:
                meter.event(when)
        elif ev.type == pg.JOYDEVICEADDED:
            window.add_joystick(ev.device_index)

    window.draw(row, status)
    deadline = clock() + period
    while not session.done and not quit_ and not stop():
        while True:  # wait for the deadline, polling input
            now = clock()
            for ev in pg.event.get():
                handle(ev, now)
            if quit_ or stop():
                break
            if status.paused:
                meter.drop_pending()
                if now - last_draw >= 0.1:
                    window.draw(row, status)
                    last_draw = now
                time.sleep(0.01)
                deadline = clock() + period
                continue
            remaining = deadline - clock()
            if remaining <= 0:
                break
            time.sleep(min(remaining, POLL_S))
        if quit_ or stop():
            break
        start = clock()
        if replay is not None:
            r = replay[session.ticks]
            if r.restart:
                session.restart()
            behavior = None if r.behavior < 0 else r.behavior
        else:
            behavior = inputs.current()
        before = len(meter.samples)
        meter.tick(start)
        row = session.tick(behavior)
        if replay is not None and session.inputs[-1].time != r.time:
            raise ValueError(f"--replay {replay_source}: row {session.ticks} is at time {r.time!r} but the session's "
                             f"tick is at {session.inputs[-1].time!r}: it was recorded with another scenario or --rate")
        if len(meter.samples) > before:
            status.last_latency_ms = meter.samples[-1] * 1e3
            status.latency = meter.stats(period)
        window.note(row)
        asking = "asked" in row and bool(row["asked"][0])
        if asking and not asked_before:  # a request starts
            status.requests += 1
            if chime is not None:
                chime.ring()
        asked_before = asking
        if on_tick is not None:
            on_tick(session.ticks)
        if replay is not None and session.ticks >= len(replay):
            break
        # draw when a frame is due and fits before the next deadline; at high rates, where it never
        # fits, at least 10 frames a second (those ticks may start late)
        now = clock()
        fits = now + 1.5 * window.draw_s < deadline + period
        if (now - last_draw >= FRAME_S * 0.9 and fits) or now - last_draw >= 0.1:
            window.draw(row, status)
            last_draw = clock()
        deadline += period
        now = clock()
        if now > deadline:  # late: skip the missed deadlines, as the loop's overrun="skip"
            status.overruns += 1
            deadline += (int((now - deadline) / period) + 1) * period
    window.draw(row, status)
    return status, meter
