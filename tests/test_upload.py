"""Upload against an in-process vehicle on loopback UDP that follows the mission protocol."""

import time

import pytest

import sprayplan
from sprayplan.errors import SprayplanError
from sprayplan.experiments.demo import SPRINKLER, court_field
from sprayplan.vehicle.mavlink import mavlink
from sprayplan.vehicle.mission import build_mission, fence_items, rally_items
from sprayplan.vehicle.upload import Link, UploadError, upload

from .mavpeer import FakeVehicle, free_udp_port

FAST = Link(timeout=0.4, retries=4, heartbeat_timeout=3.0)


@pytest.fixture(scope="module")
def demo_plan():
    return sprayplan.plan(court_field(), sprinkler=SPRINKLER, altitude=3.0)


@pytest.fixture
def vehicle(request):
    port = free_udp_port()
    peer = FakeVehicle(port, **getattr(request, "param", {})).start_and_wait()
    yield port, peer
    peer.stop()


@pytest.mark.parametrize("vehicle", [{}, {"lose_request": 4}], indirect=True)
def test_mission_fence_and_rally_upload_and_verify(vehicle, demo_plan):
    port, peer = vehicle
    mission = list(build_mission(demo_plan).items)
    fence = fence_items(demo_plan)
    rally = rally_items(demo_plan)
    messages = []
    upload(
        f"udpout:127.0.0.1:{port}",
        [
            (mavlink.MAV_MISSION_TYPE_MISSION, mission),
            (mavlink.MAV_MISSION_TYPE_FENCE, fence),
            (mavlink.MAV_MISSION_TYPE_RALLY, rally),
        ],
        FAST,
        progress=messages.append,
    )
    stored = peer.stores[mavlink.MAV_MISSION_TYPE_MISSION]
    assert [m.command for m in stored] == [i.command for i in mission]
    for message, item in zip(stored[1:], mission[1:], strict=True):
        if item.frame == mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT:
            assert message.x == round(item.x * 1e7) and message.y == round(item.y * 1e7)
    assert len(peer.stores[mavlink.MAV_MISSION_TYPE_FENCE]) == len(fence)
    assert len(peer.stores[mavlink.MAV_MISSION_TYPE_RALLY]) == 1
    assert any("verified" in m for m in messages)


@pytest.mark.parametrize("vehicle", [{"lose_request": 4}], indirect=True)
def test_a_lost_request_is_asked_again(vehicle, demo_plan):
    port, peer = vehicle
    upload(
        f"udpout:127.0.0.1:{port}",
        [(mavlink.MAV_MISSION_TYPE_MISSION, list(build_mission(demo_plan).items))],
        FAST,
    )
    assert peer.requests_sent.count(4) == 1  # the first request for item 4 never went out


@pytest.mark.parametrize("vehicle", [{"reject": mavlink.MAV_MISSION_NO_SPACE}], indirect=True)
def test_a_rejected_mission_names_the_reason(vehicle, demo_plan):
    port, _ = vehicle
    with pytest.raises(UploadError, match="MAV_MISSION_NO_SPACE"):
        upload(
            f"udpout:127.0.0.1:{port}",
            [(mavlink.MAV_MISSION_TYPE_MISSION, list(build_mission(demo_plan).items))],
            FAST,
        )


def test_no_vehicle_is_a_clear_error(demo_plan):
    port = free_udp_port()
    started = time.monotonic()
    with pytest.raises(UploadError, match="no vehicle answered") as info:
        upload(
            f"udpout:127.0.0.1:{port}",
            [(0, list(build_mission(demo_plan).items))],
            Link(timeout=0.2, retries=1, heartbeat_timeout=1.0),
        )
    assert isinstance(info.value, SprayplanError)
    assert time.monotonic() - started < 5


def test_cli_upload_of_a_plan_file(tmp_path, demo_plan, capsys):
    from sprayplan.cli import main
    from sprayplan.io.export import export

    path = export(demo_plan, tmp_path / "demo.plan")
    port = free_udp_port()
    peer = FakeVehicle(port).start_and_wait()
    try:
        code = main(["upload", str(path), "--connect", f"udpout:127.0.0.1:{port}", "--timeout", "0.4"])
    finally:
        peer.stop()
    out = capsys.readouterr().out
    assert code == 0
    assert "mission:" in out and "fence:" in out and "rally:" in out
    assert set(peer.stores) == {0, 1, 2}


def test_cli_upload_without_vehicle_exits_2(tmp_path, demo_plan, capsys):
    from sprayplan.cli import main
    from sprayplan.io.export import export

    path = export(demo_plan, tmp_path / "demo.waypoints")
    code = main(["upload", str(path), "--connect", f"udpout:127.0.0.1:{free_udp_port()}", "--wait", "0.5"])
    err = capsys.readouterr().err
    assert code == 2 and "no vehicle answered" in err and "Traceback" not in err
