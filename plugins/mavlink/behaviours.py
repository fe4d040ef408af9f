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

from executive import Behaviour, Status

from .bridge import ITEMS_KEY

SEQ, KIND, POINT, COUNT, DONE = "item_seq", "item_kind", "item_point", "item_count", "item_done"
NO_ITEM = "none"


def _link(robot):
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
        if hasattr(link, "note_waiting"):
            link.note_waiting()
        self.feedback_message = "waiting for the ground station to start the mission"
        return Status.RUNNING


class _ItemBehaviour(Behaviour):
    def __init__(self, name="", params=None, refs=None):
        super().__init__(name, params, refs)
        self.bb = self.attach_blackboard_client(name=f"{self.name} items")
        self.bb.register_key(key=ITEMS_KEY, access=Access.READ)
        for key in (SEQ, KIND, POINT, COUNT, DONE):
            self.bb.register_key(key=key, access=Access.WRITE)

    def _get(self, key, default=None):
        return self.bb.get(key) if self.bb.exists(key) else default

    def items(self) -> list:
        items = self._get(ITEMS_KEY, [])
        return items if isinstance(items, list) else []


class NextItem(_ItemBehaviour):
    TYPE = "next_item"
    DESCRIPTION = ("put the next mission item on the blackboard (item_seq, item_kind = waypoint | fire, "
                   "item_point, item_count) and succeed; running while there is none left")
    WRITES = (SEQ, KIND, POINT, COUNT, DONE)

    def update(self) -> Status:
        items = self.items()
        link = _link(self.robot)
        jump = link.take_jump() if link is not None and hasattr(link, "take_jump") else None
        seq = jump if jump is not None else self._get(SEQ, -1) + 1
        if seq >= len(items):
            self.bb.set(KIND, NO_ITEM)
            self.bb.set(DONE, True)
            self.feedback_message = f"all {len(items)} items done"
            return Status.RUNNING
        item = items[seq]
        kind = item.get("kind") if isinstance(item, dict) else None
        if kind == "waypoint":
            self.bb.set(POINT, [float(v) for v in item["point"]])
            self.bb.set(COUNT, 0)
            what = f"waypoint ({item['point'][0]:g}, {item['point'][1]:g})"
        elif kind == "fire":
            self.bb.set(COUNT, int(item.get("count", 1)))
            what = f"fire {int(item.get('count', 1))}"
        else:
            self.feedback_message = f"mission item {seq} is neither a waypoint nor a fire item: {item!r}"
            return Status.FAILURE
        self.bb.set(SEQ, seq)
        self.bb.set(KIND, kind)
        self.bb.set(DONE, False)
        if link is not None and hasattr(link, "set_current"):
            link.set_current(seq)
        self.robot.event("mission_item", seq=seq, of=len(items), item=what)
        self.feedback_message = f"item {seq + 1} of {len(items)}: {what}"
        return Status.SUCCESS


class ItemReached(_ItemBehaviour):
    TYPE = "item_reached"
    DESCRIPTION = "report the current mission item done (MISSION_ITEM_REACHED on a link) and succeed"
    WRITES = (DONE,)

    def update(self) -> Status:
        seq = self._get(SEQ, -1)
        if seq < 0 or self._get(DONE, False):
            self.feedback_message = "no item in progress"
            return Status.SUCCESS
        self.bb.set(DONE, True)
        link = _link(self.robot)
        if link is not None and hasattr(link, "item_reached"):
            link.item_reached(seq)
        self.robot.event("item_reached", seq=seq)
        self.feedback_message = f"item {seq} reached"
        return Status.SUCCESS


class AllItemsDone(_ItemBehaviour):
    TYPE = "all_items_done"
    DESCRIPTION = ("running until every mission item has been reached, then success (beside the item "
                   "loop in a parallel with policy one)")

    def update(self) -> Status:
        items = self.items()
        link = _link(self.robot)
        jumping = link is not None and hasattr(link, "jump_pending") and link.jump_pending()
        seq = self._get(SEQ, -1)
        finished = seq < 0 or self._get(DONE, False)
        if not jumping and finished and seq + 1 >= len(items):
            self.feedback_message = f"all {len(items)} items done"
            return Status.SUCCESS
        self.feedback_message = f"{seq + 1 if finished else max(0, seq)} of {len(items)} items done"
        return Status.RUNNING


BEHAVIOURS = (WaitForStart, NextItem, ItemReached, AllItemsDone)
