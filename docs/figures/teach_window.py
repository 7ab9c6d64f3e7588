"""Takes docs/figures/teach_window.png: a real `teach` session window (SDL's dummy video driver,
realtime at 20 Hz) on policy_static with forget="none", where a scripted person holds the arrow
key that avoid would press for 40 s, then lets go; the picture is the first frame after 50 s in
which the robot, driving itself, sees something near.

    .venv/bin/python docs/figures/teach_window.py [OUT.png]"""
import os
import sys

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")

import rapidadapt as ra  # noqa: E402
from rapidadapt.experiments import runs  # noqa: E402
from rapidadapt.teach import InputState, Session  # noqa: E402
from rapidadapt.teach import window as tw  # noqa: E402

out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "teach_window.png")
pygame = tw.load_pygame()
spec = runs.with_overrides(runs.load_spec("policy_static"), duration_s=120, forget="none")
session = Session(spec)
win = tw.Window(pygame, session, "rapidadapt teach policy_static")
keys = {0: pygame.K_UP, 1: pygame.K_LEFT, 2: pygame.K_RIGHT}
held = [None]
done = [False]


def person(k):
    want = ra.PolicyTeacher.act("avoid", session.world) if k < 800 else None
    if want != held[0]:
        if held[0] is not None:
            pygame.event.post(pygame.event.Event(pygame.KEYUP, key=keys[held[0]]))
        if want is not None:
            pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=keys[want]))
        held[0] = want
    if k > 1000 and (session.world.states() == 0).sum() >= 2:
        done[0] = True


status, meter = tw.interactive(win, session, InputState(3), on_tick=person, stop=lambda: done[0])
win.save(out)
win.close()
print(out, session.ticks, "ticks", meter.stats(session.period))
