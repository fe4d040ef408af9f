"""The link's access to the mission blackboard, through a py_trees Client.

At open it takes the blackboard the run starts with (the engine hands it
over, `Link.begin`) (the parameters are made
from it, bridge.py); from then on it lands a ground station's parameter on
its key, puts an uploaded mission on `mission_items`, counts the `balls` a
ground-station shot fired, and tells which keys the tree changed (to send
them back as PARAM_VALUE).  Write access is registered for exactly those
keys.
"""
from __future__ import annotations

from py_trees.blackboard import Client
from py_trees.common import Access

from executive import NO_GO_KEY

from . import bridge
from .params import ParamError

BALLS_KEY = "balls"


class LinkBlackboard:
    def __init__(self, link_loss: str, initial: dict):
        """`initial`: the run's blackboard values in the mission's key order (the
        parameters keep that order)."""
        self._client = Client(name="mavlink link")
        values = dict(initial)
        self.specs, bindings, self.skipped = bridge.bind_blackboard(values, link_loss)
        self._bindings = {b.key: b for b in bindings}                 # blackboard key -> binding
        self._by_param = {pid: b for b in bindings for pid in b.ids}  # parameter id -> binding
        self._synced = {b.key: _copy(values[b.key]) for b in bindings}
        for key in (*self._bindings, bridge.ITEMS_KEY, BALLS_KEY, NO_GO_KEY):
            self._client.register_key(key=key, access=Access.WRITE)

    def _get(self, key: str):
        try:
            return self._client.get(key)
        except KeyError:                # not on the blackboard (yet)
            return None

    def land(self, param: str, value: float):
        """A ground station set `param`: (key, the key's new value), or None when the
        parameter is on no key of this mission."""
        binding = self._by_param.get(param)
        if binding is None:
            return None
        new = bridge.from_param(binding, self._get(binding.key), param, value)
        self._client.set(binding.key, new)
        self._synced[binding.key] = _copy(new)
        return binding.key, new

    def set_items(self, items: list) -> None:
        self._client.set(bridge.ITEMS_KEY, items)

    def set_no_go(self, zones: list) -> None:
        """A fence upload's zones replace the blackboard's no-go zones (the navigation plans round them)."""
        self._client.set(NO_GO_KEY, zones)

    def balls(self):
        """The blackboard's ball count, or None when it holds none."""
        balls = self._get(BALLS_KEY)
        return balls if isinstance(balls, int) else None

    def count_balls(self, left: int) -> None:
        """A shot was fired: the blackboard's count (where it has one) is what is left."""
        if self._client.exists(BALLS_KEY):
            self._client.set(BALLS_KEY, left)

    def sync(self, vehicle) -> None:
        """Blackboard values the tree changed (e.g. balls after a shot) -> PARAM_VALUE."""
        for key, binding in self._bindings.items():
            value = self._get(key)
            if value == self._synced.get(key):
                continue
            self._synced[key] = _copy(value)
            try:
                for pid, v in bridge.to_params(binding, value).items():
                    if v != vehicle.param(pid):
                        vehicle.set_param(pid, v)
            except (ParamError, KeyError, TypeError, ValueError):
                pass                    # a value the parameter cannot hold: the parameter keeps its own


def _copy(value):
    return list(value) if isinstance(value, (list, tuple)) else value
