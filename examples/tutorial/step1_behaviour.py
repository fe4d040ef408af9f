"""Tutorial step 1: a behaviour with an input port and an output port.

`countdown` counts down from `start`, one step per tick, writing what is left
to its output `remaining` (by default the blackboard key `remaining`; a
mission may name another key). It succeeds when nothing is left.
"""
from executive import Behaviour, Output, Port, Status


class Countdown(Behaviour):
    TYPE = "countdown"
    DESCRIPTION = "count down from `start`, one step per tick, then succeed"
    PORTS = (
        Port("start", "int", 3, description="where to start", min=0),
        Output("remaining", "int", "remaining", description="what is left, written every tick"),
    )

    def initialise(self):
        # work starts here, not in __init__: a node may run many times
        self.left = self.param("start")

    def update(self):
        # never block: do one step and say how it went
        self.write("remaining", self.left)
        if self.left == 0:
            return Status.SUCCESS
        self.left -= 1
        self.feedback_message = f"{self.left + 1} to go"
        return Status.RUNNING


def register(registry):
    registry.add_behaviour(Countdown)
