"""Behaviours for missions run from a ground station: wait for start, carry out mission items.

Mission items are the blackboard's `mission_items` (a ground station's
upload, or an instructions file's `items`): {"kind": "waypoint", "point":
[x, y]} (tiles) and {"kind": "fire", "count": n}.  `next_item` puts the next
one on the blackboard for the tree to act on, `item_reached` reports it done
(MISSION_ITEM_REACHED on a link), `all_items_done` ends the loop:

    parallel (policy one)
      all_items_done                       running until every item is reached
      repeat
        sequence
          next_item                        item_seq, item_kind, item_point, item_count
          selector [check item_kind != waypoint, go_to ${item_point}]
          selector [check item_kind != fire,     fire ${item_count}]
          item_reached

(missions/waypoints.yaml).  Without a link the items simply run in order; with
one, the ground station may set the current item (MISSION_SET_CURRENT) or
upload a new mission: the next item is then the one it named, or the new
mission's first.
"""
from __future__ import annotations

from py_trees.common import Access

from executive import Behaviour, Output, Status

from .bridge import ITEM_KEYS, ITEMS_KEY

SEQ, KIND, POINT, COUNT, DONE = ITEM_KEYS      # next_item's outputs' keys (no parameters)
NO_ITEM = "none"


def _link(robot):
    """The robot's link, or None on a robot without one."""
    return robot.module("link") if robot is not None and robot.has("link") else None


class WaitForStart(Behaviour):
    TYPE = "wait_for_start"
    DESCRIPTION = ("running until the ground station says start (MISSION_START); succeeds at once on a "
                   "robot without a link, or when the start already came (instructions sent in-process)")

    def update(self) -> Status:
        link = _link(self.robot)
        if link is None or link.started():
            self.feedback_message = ""
            return Status.SUCCESS
        link.note_waiting()
        self.feedback_message = "waiting for the ground station to start the mission"
        return Status.RUNNING


class _ItemBehaviour(Behaviour):
    """Reads `mission_items` and the item keys `next_item` writes (its outputs'
    default keys: item_reached and all_items_done read those)."""

    READ_KEYS: tuple[str, ...] = ()

    def __init__(self, name="", params=None, refs=None):
        super().__init__(name, params, refs)
        self.bb = self.attach_blackboard_client(name=f"{self.name} items")
        for key in (ITEMS_KEY, *self.READ_KEYS):
            self.bb.register_key(key=key, access=Access.READ)

    def _get(self, key, default=None):
        return self.bb.get(key) if self.bb.exists(key) else default

    def _own(self, output: str, default):
        """The value this node's output holds, or default before it was written."""
        return self.read_output(output) if self.written(output) else default

    def items(self) -> list:
        items = self._get(ITEMS_KEY, [])
        return items if isinstance(items, list) else []


class NextItem(_ItemBehaviour):
    TYPE = "next_item"
    DESCRIPTION = ("put the next mission item on the blackboard (item_seq, item_kind = waypoint | fire, "
                   "item_point, item_count) and succeed; running while there is none left")
    PORTS = (
        Output("seq", "int", SEQ, description="the item's index in mission_items"),
        Output("kind", "str", KIND, description="waypoint, fire, or none once every item is done"),
        Output("point", "point", POINT, description="a waypoint item's point", unit="tiles"),
        Output("count", "int", COUNT, description="a fire item's balls (0 for a waypoint)"),
        Output("done", "bool", DONE, description="false while the item is under way"),
    )

    def update(self) -> Status:
        items = self.items()
        link = _link(self.robot)
        jump = link.take_jump() if link is not None else None
        seq = jump if jump is not None else self._own("seq", -1) + 1
        if seq >= len(items):
            self.write("kind", NO_ITEM)
            self.write("done", True)
            self.feedback_message = f"all {len(items)} items done"
            return Status.RUNNING
        item = items[seq]
        kind = item.get("kind") if isinstance(item, dict) else None
        if kind == "waypoint":
            self.write("point", [float(v) for v in item["point"]])
            self.write("count", 0)
            what = f"waypoint ({item['point'][0]:g}, {item['point'][1]:g})"
        elif kind == "fire":
            self.write("count", int(item.get("count", 1)))
            what = f"fire {int(item.get('count', 1))}"
        else:
            self.feedback_message = f"mission item {seq} is neither a waypoint nor a fire item: {item!r}"
            return Status.FAILURE
        self.write("seq", seq)
        self.write("kind", kind)
        self.write("done", False)
        if link is not None:
            link.set_current(seq)
        self.robot.event("mission_item", seq=seq, of=len(items), item=what)
        self.feedback_message = f"item {seq + 1} of {len(items)}: {what}"
        return Status.SUCCESS


class ItemReached(_ItemBehaviour):
    TYPE = "item_reached"
    DESCRIPTION = "report the current mission item done (MISSION_ITEM_REACHED on a link) and succeed"
    PORTS = (Output("done", "bool", DONE, description="set true: the item is done"),)
    READ_KEYS = (SEQ,)

    def update(self) -> Status:
        seq = self._get(SEQ, -1)
        if seq < 0 or self._own("done", False):
            self.feedback_message = "no item in progress"
            return Status.SUCCESS
        self.write("done", True)
        link = _link(self.robot)
        if link is not None:
            link.item_reached(seq)
        self.robot.event("item_reached", seq=seq)
        self.feedback_message = f"item {seq} reached"
        return Status.SUCCESS


class AllItemsDone(_ItemBehaviour):
    TYPE = "all_items_done"
    DESCRIPTION = ("running until every mission item has been reached, then success (beside the item "
                   "loop in a parallel with policy one)")
    READ_KEYS = (SEQ, DONE)

    def update(self) -> Status:
        items = self.items()
        link = _link(self.robot)
        jumping = link is not None and link.jump_pending()
        seq = self._get(SEQ, -1)
        finished = seq < 0 or self._get(DONE, False)
        if not jumping and finished and seq + 1 >= len(items):
            self.feedback_message = f"all {len(items)} items done"
            return Status.SUCCESS
        self.feedback_message = f"{seq + 1 if finished else max(0, seq)} of {len(items)} items done"
        return Status.RUNNING


BEHAVIOURS = (WaitForStart, NextItem, ItemReached, AllItemsDone)
