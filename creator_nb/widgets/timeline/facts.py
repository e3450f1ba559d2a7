"""What the timeline's modules share: its spans, its tick and the events it takes."""

__all__ = ["KEYING_LENGTH", "TICK_MS", "EVENTS"]

#: Seconds the slider spans while keying a clip that has no duration yet:
#: CREATOR's six key slots half a second apart.
KEYING_LENGTH = 2.5

#: Milliseconds between two updates of the slider and time label while the browser plays:
#: 10 a second, smooth enough to read and ~30 widget messages a second (a tick up, slider and label down).
TICK_MS = 100

EVENTS = ("play", "pause", "toggle", "scrub", "loop", "fps", "clip", "set_key", "delete_key",
          "record", "step", "slot", "key_step")
