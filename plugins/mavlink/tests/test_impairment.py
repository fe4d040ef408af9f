"""Link faults on the vehicle's datagrams: lost both ways, or held for the delay, each with
its own address, then in order."""
from plugins.mavlink.impairment import Impairment


class Wire:
    def __init__(self):
        self.pending, self.sent = [], []

    def recv(self):
        return self.pending.pop(0) if self.pending else (b"", None)

    def write(self, data, destinations):
        self.sent.append((data, destinations))


def test_a_lost_link_drops_both_ways_and_counts():
    wire, stats = Wire(), {}
    imp = Impairment(wire.recv, wire.write, stats)
    imp.lost = True
    wire.pending = [(b"a", ("gcs", 1)), (b"b", ("gcs", 1))]
    assert imp.receive(None) == (b"", None)
    imp.send(b"x", {("gcs", 1)})
    assert wire.sent == [] and stats["fault_dropped_in"] == 2 and stats["fault_dropped_out"] == 1
    imp.lost = False
    assert not imp.active  # over: nothing held, the link is as it was


def test_a_slow_link_holds_each_datagram_for_the_delay_then_in_order():
    wire, stats = Wire(), {}
    imp = Impairment(wire.recv, wire.write, stats)
    imp.delay_s = 0.5
    imp.release(10.0)
    wire.pending = [(b"a", ("g1", 1)), (b"b", ("g2", 2))]
    assert imp.receive(("old", 0)) == (b"", ("old", 0))  # arrived, not yet due
    imp.send(b"x", {("g1", 1)})
    imp.release(10.49)
    assert imp.receive(("old", 0)) == (b"", ("old", 0)) and wire.sent == []
    imp.release(10.5)
    assert wire.sent == [(b"x", {("g1", 1)})]
    assert imp.receive(None) == (b"a", ("g1", 1)) and imp.receive(None) == (b"b", ("g2", 2))
    imp.delay_s = 0.0
    imp.send(b"y", None)  # nothing held any more: straight through
    assert wire.sent[-1] == (b"y", None) and stats["fault_delayed"] == 3
