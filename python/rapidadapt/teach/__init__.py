"""Teach it yourself: a person's keyboard or joystick input as the teacher of the real ControlLoop
(`rapidadapt teach`). session: the loop, the recording and the files, without pygame; inputs: keys
and stick to behaviors, latency; window: the pygame window and the realtime loop."""
from .inputs import InputState, LatencyMeter, stick_behavior
from .session import HumanTeacher, InputRow, Session, load_resumed, read_inputs, write_files, write_inputs

__all__ = ["HumanTeacher", "InputRow", "InputState", "LatencyMeter", "Session", "load_resumed", "read_inputs",
           "stick_behavior", "write_files", "write_inputs"]
