"""Missions uploaded to and flown by a real ArduCopter (SITL, ``../shared/sitl``).

Each test starts its own vehicle in a scratch directory (tests/sitl.py). Uploads go through
``sprayplan upload`` as a user runs it; what the vehicle then holds is read back over a
second link with pymavlink alone and compared with the file as pymavlink's own reader reads
it, on what ArduPilot keeps of each item. Flights are judged by sprayplan's judge on the
flown track and the pump's PWM.
"""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from pymavlink import mavwp
from shapely.geometry import Point, Polygon, box

import sprayplan
from sprayplan.core.field import Field
from sprayplan.core.track import Track
from sprayplan.evaluate.flown import judge_track, recommend_spray_speed_min
from sprayplan.experiments import demo
from sprayplan.geometry.geodesy import GeodeticPoint
from sprayplan.io.export import export
from sprayplan.io.geojson import write_plan
from sprayplan.vehicle.mavlink import mavlink
from sprayplan.vehicle.mission import MissionOptions, mission_holds
from sprayplan.vehicle.sorties import Resources

from . import sitl

pytestmark = [pytest.mark.sitl, pytest.mark.skipif(not sitl.available(), reason=sitl.why_missing())]

ORIGIN = GeodeticPoint(*sitl.HOME[:2])
GUARD = Path(sprayplan.__file__).parent / "vehicle" / "scripts" / "pump_guard.lua"
LOCATION = (mavlink.MAV_CMD_NAV_WAYPOINT, mavlink.MAV_CMD_NAV_TAKEOFF, mavlink.MAV_CMD_NAV_LAND)


TRACKING_MARGIN_M = {2.0: 0.01, 4.0: 0.04}
"""The planning margin for SITL's cross-track error on the headland legs, by speed (m/s):
measured in docs/missions.md, "Margin"."""


def court_plan(margin: float = 0.0):
    field = demo.court_field()
    start = field.to_local(np.array([[demo.COURT_CENTRE.lat, demo.COURT_CENTRE.lon]]))[0]
    return sprayplan.plan(
        field, sprinkler=demo.SPRINKLER, altitude=demo.ALTITUDE_M, start=start, end=start, margin=margin
    )


def obstacle_plan(margin: float = 0.0):
    site = Polygon(
        box(0, 0, 44, 30).exterior.coords,
        [box(10, 9, 16, 14).exterior.coords, box(28, 15, 33, 21).exterior.coords],
    )
    return sprayplan.plan(Field.from_local(site, ORIGIN, "plaza"), radius=2.5, margin=margin)


def home_of(plan) -> tuple[float, float, float]:
    lat, lon = plan.field.to_geodetic(plan.start)[0]
    return float(lat), float(lon), sitl.HOME[2]


def assert_vehicle_keeps(sent: list, kept: list, kind: int) -> None:
    """What ArduPilot stores of each item: commands in order; position, frame and altitude
    (to the centimetre) of commands stored with a location, frame 0 for the others; a
    waypoint's hold, the sprayer's state, the speed and the yaw as sent."""
    assert [k.command for k in kept] == [s.command for s in sent]
    for k, (s, v) in enumerate(zip(sent, kept, strict=True)):
        if k == 0 and kind == mavlink.MAV_MISSION_TYPE_MISSION:
            continue  # home: the vehicle's own
        if s.command in LOCATION or kind != mavlink.MAV_MISSION_TYPE_MISSION:
            assert abs(v.x - round(s.x * 1e7)) <= 1 and abs(v.y - round(s.y * 1e7)) <= 1, k
        if s.command in LOCATION:
            assert v.frame == s.frame and abs(v.z - s.z) <= 0.011, k
        elif kind == mavlink.MAV_MISSION_TYPE_MISSION:
            assert v.frame == mavlink.MAV_FRAME_GLOBAL, k  # ArduPilot keeps no frame for these
        if s.command in (
            mavlink.MAV_CMD_NAV_WAYPOINT,
            mavlink.MAV_CMD_DO_SPRAYER,
            mavlink.MAV_CMD_CONDITION_YAW,
        ):
            assert v.param1 == pytest.approx(s.param1), k
        if s.command == mavlink.MAV_CMD_DO_CHANGE_SPEED:
            assert v.param2 == pytest.approx(s.param2), k
        if kind == mavlink.MAV_MISSION_TYPE_FENCE and s.command != mavlink.MAV_CMD_NAV_FENCE_RETURN_POINT:
            assert v.param1 == s.param1, k  # the polygon's vertex count


def waypoint_file(path: Path) -> list:
    loader = mavwp.MAVWPLoader()
    loader.load(str(path))
    return [loader.wp(i) for i in range(loader.count())]


class _Item:
    """A .plan's item in the form the comparison reads."""

    def __init__(self, command, frame, params, x, y, z):
        self.command, self.frame, self.x, self.y, self.z = command, frame, x, y, z
        self.param1, self.param2 = params[0], params[1]


def plan_file(path: Path) -> dict[int, list]:
    """The mission, fence and rally items of a QGroundControl .plan, from its JSON."""
    document = json.loads(path.read_text())
    mission = [
        _Item(
            i["command"],
            i["frame"],
            i["params"],
            i["params"][4] or 0.0,
            i["params"][5] or 0.0,
            i["params"][6] or 0.0,
        )
        for i in document["mission"]["items"]
    ]
    home = document["mission"]["plannedHomePosition"]
    mission.insert(0, _Item(16, 0, [0, 0, 0, 0], home[0], home[1], home[2]))
    fence = []
    for polygon in document["geoFence"]["polygons"]:
        command = (
            mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION
            if polygon["inclusion"]
            else mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION
        )
        fence += [
            _Item(command, 0, [len(polygon["polygon"]), 0], lat, lon, 0.0) for lat, lon in polygon["polygon"]
        ]
    rally = [_Item(mavlink.MAV_CMD_NAV_RALLY_POINT, 3, [0, 0], *p) for p in document["rallyPoints"]["points"]]
    return {
        mavlink.MAV_MISSION_TYPE_MISSION: mission,
        mavlink.MAV_MISSION_TYPE_FENCE: fence,
        mavlink.MAV_MISSION_TYPE_RALLY: rally,
    }


# --- upload ----------------------------------------------------------------------------


def test_waypoints_uploaded_right_after_boot_are_held_as_sent(tmp_path):
    path = export(court_plan(), tmp_path / "court.waypoints")
    with sitl.Vehicle(tmp_path / "vehicle") as vehicle:  # no waiting for it to settle
        result = sitl.upload(vehicle, path, "--wait", "30")
        assert result.returncode == 0, result.stderr
        sent = waypoint_file(path)
        assert f"mission: {len(sent)} items uploaded and verified" in result.stdout
        kept = sitl.download(vehicle, mavlink.MAV_MISSION_TYPE_MISSION)
    assert_vehicle_keeps(sent, kept, mavlink.MAV_MISSION_TYPE_MISSION)


def test_a_plan_uploads_its_mission_fence_with_exclusions_and_rally(tmp_path):
    path = export(obstacle_plan(), tmp_path / "plaza.plan")
    expected = plan_file(path)
    assert sum(1 for i in expected[mavlink.MAV_MISSION_TYPE_FENCE] if i.command == 5002) > 0  # exclusions
    with sitl.Vehicle(tmp_path / "vehicle") as vehicle:
        vehicle.wait_ready()
        result = sitl.upload(vehicle, path)
        assert result.returncode == 0, result.stderr
        for kind in (
            mavlink.MAV_MISSION_TYPE_MISSION,
            mavlink.MAV_MISSION_TYPE_FENCE,
            mavlink.MAV_MISSION_TYPE_RALLY,
        ):
            assert_vehicle_keeps(expected[kind], sitl.download(vehicle, kind), kind)
    assert "fence: " in result.stdout and "rally: 1 items uploaded and verified" in result.stdout


def test_the_map_page_uploads_its_plan_as_the_vehicle_keeps_it(tmp_path):
    from starlette.testclient import TestClient

    from sprayplan.cli.serve import settings_reader
    from sprayplan.web.app import create_app

    lat, lon = sitl.HOME[:2]
    m_lat, m_lon = 1 / 110_800.0, 1 / 104_900.0

    def ring(points):
        return [[lat + y * m_lat, lon + x * m_lon] for x, y in points]

    body = {
        "field": {
            "fields": [ring([(0, 0), (40, 0), (40, 25), (0, 25)])],
            "holes": [ring([(15, 8), (21, 8), (21, 14), (15, 14)])],
        },
        "start": [lat + 2 * m_lat, lon + 2 * m_lon],
        "settings": {"radius": 2.5},
    }
    page = TestClient(create_app(settings_reader()), base_url="http://127.0.0.1")
    path = tmp_path / "page.plan"
    path.write_bytes(page.post("/api/export/plan", json=body).content)
    expected = plan_file(path)
    with sitl.Vehicle(tmp_path / "vehicle") as vehicle:
        vehicle.wait_ready()
        answer = page.post("/api/upload", json={**body, "connect": vehicle.upload_address})
        lines = [json.loads(line) for line in answer.text.splitlines()]
        assert "done" in lines[-1], lines[-1]
        kept = {kind: sitl.download(vehicle, kind) for kind in expected}
    progress = [line["progress"] for line in lines[:-1]]
    assert f"mission: {len(expected[0])} items uploaded and verified" in progress
    for kind, items in expected.items():
        assert_vehicle_keeps(items, kept[kind], kind)


def test_a_fence_file_uploads_as_the_vehicle_keeps_fences(tmp_path):
    path = export(obstacle_plan(), tmp_path / "plaza.fence")
    with sitl.Vehicle(tmp_path / "vehicle") as vehicle:
        vehicle.wait_ready()
        result = sitl.upload(vehicle, path)
        assert result.returncode == 0, result.stderr
        kept = sitl.download(vehicle, mavlink.MAV_MISSION_TYPE_FENCE)
    assert_vehicle_keeps(waypoint_file(path), kept, mavlink.MAV_MISSION_TYPE_FENCE)


def test_an_upload_through_a_link_losing_15_percent_of_messages_both_ways_is_exact(tmp_path):
    path = export(obstacle_plan(), tmp_path / "plaza.plan")
    expected = plan_file(path)
    with sitl.Vehicle(tmp_path / "vehicle") as vehicle:
        vehicle.wait_ready()
        proxy = sitl.LossyProxy(vehicle.port + 2, drop=0.15, seed=7)
        try:
            result = sitl.upload(
                vehicle, path, "--timeout", "0.3", "--retries", "12", address=f"tcp:127.0.0.1:{proxy.port}"
            )
        finally:
            proxy.close()
        assert result.returncode == 0, result.stderr
        for kind in expected:
            assert_vehicle_keeps(expected[kind], sitl.download(vehicle, kind), kind)
    assert proxy.dropped["up"] > 10 and proxy.dropped["down"] > 10  # it really lost messages


def test_a_mission_the_vehicle_refuses_is_reported_with_its_reason(tmp_path):
    plan = obstacle_plan()
    path = export(plan, tmp_path / "bad.fence")
    lines = path.read_text().splitlines()
    cells = lines[2].split("\t")  # the first vertex of the inclusion polygon
    cells[4] = "2"  # a polygon of 2 vertices cannot be a fence
    lines[2] = "\t".join(cells)
    path.write_text("\n".join(lines) + "\n")
    with sitl.Vehicle(tmp_path / "vehicle") as vehicle:
        vehicle.wait_ready()
        result = sitl.upload(vehicle, path)
    assert result.returncode == 2
    assert (
        "rejected" in result.stderr and "MAV_MISSION_" in result.stderr and "Traceback" not in result.stderr
    )


# --- flights ---------------------------------------------------------------------------


def advised_params(plan, options: MissionOptions) -> dict:
    """The parameters ``sprayplan plan`` advises for the plan's mission."""
    advised, _ = recommend_spray_speed_min(plan, holds=mission_holds(plan, options))
    return {"WP_YAW_BEHAVIOR": 0, "SPRAY_SPEED_MIN": round(advised * 100)}


def fly_and_judge(tmp_path, plan):
    """Upload the plan's mission (as ``sprayplan plan --mission`` writes it) to a vehicle
    standing at its take-off point, with the fence enabled and the parameters
    ``sprayplan plan`` advises, fly it, and judge the flight: the telemetry, the track, its
    figures and the mission's start (s, the vehicle's clock)."""
    options = MissionOptions()
    path = export(plan, tmp_path / "mission.plan", options)
    params = {**advised_params(plan, options), "FENCE_ENABLE": 1, "FENCE_ACTION": 1}  # RTL on a breach
    with sitl.Vehicle(tmp_path / "vehicle", home=home_of(plan)) as vehicle:
        telemetry, _, started = sitl.fly_mission(vehicle, path, params)
    track = sitl.as_track(telemetry, plan.field, started)
    return telemetry, track, judge_track(plan, track), started


def assert_flown_inside_and_complete(telemetry, track, figures, plan) -> None:
    assert telemetry.fence_breaches == 0, telemetry.texts
    assert [mode for _, mode in telemetry.modes] == ["AUTO"], telemetry.modes  # no RTL, no failsafe
    assert np.hypot(*(track.points[-1] - plan.end)) < 1.0  # landed where the mission ends
    assert figures.excursion_outside_field_m <= 1e-3  # never outside the field, nor over an obstacle
    assert figures.coverage_reachable >= 0.995
    assert figures.off_target_area_m2 <= 1.0


def test_the_court_is_flown_inside_with_the_elliptical_sprinkler_across_the_lines(tmp_path):
    plan = court_plan(margin=TRACKING_MARGIN_M[2.0])
    telemetry, track, figures, started = fly_and_judge(tmp_path, plan)
    assert_flown_inside_and_complete(telemetry, track, figures, plan)
    positions, _ = telemetry.arrays()
    headings = positions[positions[:, 0] >= started, 5]  # the track's samples (sitl.as_track)
    held = (90.0 - math.degrees(plan.footprint.heading)) % 360.0  # ENU angle to compass
    spraying = track.sprayed & (track.altitudes[:-1] > 0.9 * plan.altitude)
    error = np.abs((headings[:-1][spraying] - held + 180.0) % 360.0 - 180.0)
    assert spraying.sum() > 50 and error.max() <= 5.0


def test_a_field_with_two_obstacles_is_flown_round_them_inside_its_fence(tmp_path):
    plan = obstacle_plan(margin=TRACKING_MARGIN_M[2.0])
    telemetry, track, figures, _ = fly_and_judge(tmp_path, plan)
    assert_flown_inside_and_complete(telemetry, track, figures, plan)


def test_a_round_plaza_drawn_as_a_buffered_point_is_sprayed_all_round_at_the_advised_pump_speed(tmp_path):
    """A circle as GIS software draws one (a point buffered, 64 vertices): ArduCopter crawls
    its headland ring of 2 m legs at about 0.8 m/s, and the advice keeps its margin below
    that speed. Advised at 80 cm/s, the model's own threshold, the pump paused round the
    ring (reachable coverage 0.921)."""
    field = Field.from_local(Point(0.0, 0.0).buffer(20.0, quad_segs=16), ORIGIN, "round plaza")
    plan = sprayplan.plan(field, radius=2.5, speed=4.0, margin=TRACKING_MARGIN_M[4.0])
    telemetry, track, figures, _ = fly_and_judge(tmp_path, plan)
    assert_flown_inside_and_complete(telemetry, track, figures, plan)


def test_a_round_plaza_drawn_with_256_vertices_is_flown_on_fewer_and_a_third_faster(tmp_path):
    """The same plaza with 256 vertices, half-metre edges: ArduCopter crawls them (flown as
    drawn: 478 s in SITL, 475 s in the model). Planned on a copy within 1 cm of its edge, it
    is flown inside and complete in at most 0.75 of the model's time for the drawn one."""
    from sprayplan.evaluate.flown import flown_figures

    polygon = Point(0.0, 0.0).buffer(20.0, quad_segs=64)
    as_drawn = sprayplan.plan(Field.from_local(polygon, ORIGIN), radius=2.5, speed=4.0, simplify=0)
    field = Field.from_local(polygon, ORIGIN, "round plaza, 256 vertices")
    plan = sprayplan.plan(field, radius=2.5, speed=4.0, margin=TRACKING_MARGIN_M[4.0])
    assert any("simplified" in note for note in plan.notes)
    telemetry, track, figures, _ = fly_and_judge(tmp_path, plan)
    assert_flown_inside_and_complete(telemetry, track, figures, plan)
    assert figures.flight_time_s <= 0.75 * flown_figures(as_drawn).flight_time_s


def test_the_shortest_route_with_open_rings_is_flown_inside_and_complete(tmp_path):
    """The contour design's shortest route on a triangle: the frontier split at a cut, the
    inner rings left open there and entered on diagonals. ArduCopter flies it inside the
    fence and wets what the plan wets. (At 4 m/s this triangle's sharp corners are cut:
    0.9932 flown against 0.9938 for the ring design, 2026-12-22.)"""
    from shapely.geometry import Polygon as ShapelyPolygon

    triangle = ShapelyPolygon([(0.0, 0.0), (36.0, 0.0), (14.0, 30.0)])
    field = Field.from_local(triangle, ORIGIN, "triangle")
    plan = sprayplan.plan(
        field, radius=2.5, speed=2.0, design="contour", objective="length", margin=TRACKING_MARGIN_M[2.0]
    )
    assert plan.details["split_frontier"]
    telemetry, track, figures, _ = fly_and_judge(tmp_path, plan)
    assert_flown_inside_and_complete(telemetry, track, figures, plan)


def test_the_shortest_route_with_a_spike_is_flown_inside_and_complete(tmp_path):
    """A small triangle whose ``M''`` is a sliver: the shortest route is its headland ring,
    split where a short spike in and back wets ``M''`` (a U-turn at the spike's tip).
    ArduCopter flies it inside the fence and wets what the plan wets."""
    from shapely.geometry import Polygon as ShapelyPolygon

    side = 2.0 * math.sqrt(3.0) * 6.0  # inradius 6 m: M'' is a triangle of inradius 1 m at r = 2.5 m
    triangle = ShapelyPolygon([(0.0, 0.0), (side, 0.0), (side / 2.0, side * math.sqrt(3.0) / 2.0)])
    field = Field.from_local(triangle, ORIGIN, "small triangle")
    plan = sprayplan.plan(field, radius=2.5, speed=2.0, objective="length", margin=TRACKING_MARGIN_M[2.0])
    assert plan.details["spike"] and plan.details["split_frontier"]
    telemetry, track, figures, _ = fly_and_judge(tmp_path, plan)
    assert_flown_inside_and_complete(telemetry, track, figures, plan)


def test_a_hectare_is_flown_in_sorties_one_after_another(tmp_path):
    field = Field.from_local(box(0, 0, 100, 100), ORIGIN, "hectare")
    plan = sprayplan.plan(
        field, radius=5.0, speed=4.0, resources=Resources(tank=8.0, rate=20.0), margin=TRACKING_MARGIN_M[4.0]
    )
    assert len(plan.sorties) >= 2
    options = MissionOptions()
    tracks = []
    with sitl.Vehicle(tmp_path / "vehicle", home=home_of(plan)) as vehicle:
        for k, sortie in enumerate(plan.sorties):
            path = export(sortie.plan, tmp_path / f"sortie-{k + 1}.waypoints", options)
            telemetry, _, started = sitl.fly_mission(vehicle, path, advised_params(sortie.plan, options))
            track = sitl.as_track(telemetry, plan.field, started)
            figures = judge_track(sortie.plan, track)
            assert figures.excursion_outside_field_m <= 1e-3
            assert np.hypot(*(track.points[-1] - sortie.plan.end)) < 1.0  # back at the refill point
            tracks.append(track)
    together = joined(tracks)
    figures = judge_track(plan, together)
    assert figures.coverage_reachable >= 0.995 and figures.off_target_area_m2 <= 1.0


def joined(tracks: list[Track]) -> Track:
    """Several flights as one track, the pump off between them."""
    time, points, altitudes, pumping, offset = [], [], [], [], 0.0
    for track in tracks:
        time.append(track.time - track.time[0] + offset)
        points.append(track.points)
        altitudes.append(track.altitudes)
        pump = track.pumping.copy()
        pump[-1] = False
        pumping.append(pump)
        offset = time[-1][-1] + 1.0
    return Track(
        np.concatenate(time), np.concatenate(points), np.concatenate(altitudes), np.concatenate(pumping)
    )


def test_a_battery_failsafe_stops_the_pump_and_resume_finishes_the_field(tmp_path):
    field = Field.from_local(box(0, 0, 60, 30), ORIGIN, "rectangle")
    plan = sprayplan.plan(field, radius=2.5, speed=4.0)
    plan_path = write_plan(plan, tmp_path / "plan.geojson")
    log = tmp_path / "flight.tlog"
    options = MissionOptions()
    mission = export(plan, tmp_path / "mission.waypoints", options)
    advised = advised_params(plan, options)
    with sitl.Vehicle(tmp_path / "vehicle", home=home_of(plan), scripts=[GUARD]) as vehicle:
        vehicle.link.setup_logfile(str(log))  # the ground station's telemetry log
        failsafe = sitl.BatteryFailsafe(vehicle, after_s=40.0)  # mid-line, the pump running
        telemetry, _, started = sitl.fly_mission(
            vehicle, mission, {**advised, **sitl.BatteryFailsafe.PARAMS}, on_sample=failsafe
        )
    assert failsafe.fired is not None
    left = next(t for t, mode in telemetry.modes if mode != "AUTO")
    assert [mode for _, mode in telemetry.modes][:2] == ["AUTO", "RTL"]
    pump = np.array(telemetry.pump)
    assert pump[(pump[:, 0] > left - 1.0) & (pump[:, 0] < left), 1].max() > 1100  # it was spraying
    after = pump[pump[:, 0] >= left + 1.0, 1]
    assert len(after) and after.max() <= sitl.PUMP_OFF_PWM  # off within 1 s of leaving AUTO, and stays off
    first = sitl.as_track(telemetry, plan.field, started)

    resumed = tmp_path / "resume.waypoints"
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "sprayplan",
            "resume",
            str(plan_path),
            "--log",
            str(log),
            "--mission",
            str(resumed),
        ],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stderr
    assert "resuming at" in result.stdout
    with sitl.Vehicle(tmp_path / "fresh-battery", home=home_of(plan)) as vehicle:
        telemetry, _, started = sitl.fly_mission(vehicle, resumed, advised)
    second = sitl.as_track(telemetry, plan.field, started)
    assert judge_track(plan, first).coverage_reachable < 0.9
    figures = judge_track(plan, joined([first, second]))
    assert figures.coverage_reachable >= 0.995 and figures.excursion_outside_field_m <= 1e-3
