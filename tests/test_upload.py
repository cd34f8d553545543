"""Upload where no vehicle answers. Uploads to a real vehicle are in tests/test_sitl.py:
an in-process peer written for the tests accepted what the real ArduPilot refused."""

import socket
import time

import pytest

import sprayplan
from sprayplan.errors import SprayplanError
from sprayplan.experiments.demo import SPRINKLER, court_field
from sprayplan.vehicle.mission import build_mission
from sprayplan.vehicle.upload import Link, UploadError, upload


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def demo_plan():
    return sprayplan.plan(court_field(), sprinkler=SPRINKLER, altitude=3.0)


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


def test_cli_upload_without_vehicle_exits_2(tmp_path, demo_plan, capsys):
    from sprayplan.cli import main
    from sprayplan.io.export import export

    path = export(demo_plan, tmp_path / "demo.waypoints")
    code = main(["upload", str(path), "--connect", f"udpout:127.0.0.1:{free_udp_port()}", "--wait", "0.5"])
    err = capsys.readouterr().err
    assert code == 2 and "no vehicle answered" in err and "Traceback" not in err
