import pytest

from .helpers import Rig


@pytest.fixture
def rig():
    """A vehicle and a connected ground station on loopback; no handler may have raised."""
    r = Rig()
    r.gcs.connect()
    yield r
    assert r.vehicle.stats()["handler_errors"] == 0
    r.close()
