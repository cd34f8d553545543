"""Mission files read back in the reference readers, and the mission's content."""

import json
import math
import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from pymavlink import mavwp

import sprayplan
from sprayplan.experiments.demo import SPRINKLER, court_field
from sprayplan.io.export import export
from sprayplan.vehicle.autopilot import AutopilotModel, mission_path
from sprayplan.vehicle.geofence import FENCE_ITEMS_MAX, FENCE_TOLERANCE_SHARE, geofence
from sprayplan.vehicle.mavlink import mavlink
from sprayplan.vehicle.mission import MissionOptions, build_mission, compass_heading, mission_holds

NAV = mavlink.MAV_CMD_NAV_WAYPOINT
SPRAYER = mavlink.MAV_CMD_DO_SPRAYER


@pytest.fixture(scope="module")
def court_plan():
    return sprayplan.plan(court_field(), radius=2.0, altitude=3.0)


@pytest.fixture(scope="module")
def ellipse_plan():
    return sprayplan.plan(court_field(), sprinkler=SPRINKLER, altitude=3.0)


def _load(path):
    loader = mavwp.MAVWPLoader()
    loader.load(str(path))
    return [loader.wp(i) for i in range(loader.count())]


def _sprayer_state_per_leg(items, firmware="ardupilot"):
    """Sprayer state along each leg between consecutive waypoints, as a flight executes
    (the take-off climbs at the first plan waypoint, the landing descends at the last)."""
    state, legs = False, []
    navs = (NAV, mavlink.MAV_CMD_NAV_TAKEOFF)
    for item in items[1:]:
        if item.command in navs:
            legs.append(state)
        elif item.command == SPRAYER:
            state = item.param1 > 0
        elif item.command == mavlink.MAV_CMD_DO_SET_ACTUATOR:
            state = np.nanmax([item.param1, item.param2, item.param3, item.param4, item.x, item.y]) > 0
    return legs[1:]  # the leg into the take-off point is the climb


def test_waypoints_file_reads_back_in_pymavlink(tmp_path, court_plan):
    path = export(court_plan, tmp_path / "m.waypoints")
    items = _load(path)
    mission = build_mission(court_plan)
    assert len(items) == len(mission.items)
    for got, want in zip(items, mission.items, strict=True):
        assert (got.command, got.frame) == (want.command, want.frame)
        assert got.x == pytest.approx(want.x, abs=1e-7) and got.y == pytest.approx(want.y, abs=1e-7)
        assert got.z == pytest.approx(want.z, abs=1e-6)
    assert items[0].frame == mavlink.MAV_FRAME_GLOBAL and items[1].command == mavlink.MAV_CMD_NAV_TAKEOFF
    assert items[2].command == mavlink.MAV_CMD_DO_CHANGE_SPEED and items[2].param2 == court_plan.speed
    assert items[-1].command == mavlink.MAV_CMD_NAV_LAND
    last_waypoint = [i for i in items[:-1] if i.command == NAV][-1]
    assert (items[-1].x, items[-1].y) == (last_waypoint.x, last_waypoint.y)  # straight down at the end
    # every point of the mission path is a position item, in order, at its altitude above
    # home, and among them every plan waypoint (a held corner after its stop)
    positions = [i for i in items[1:] if i.command in (NAV, mavlink.MAV_CMD_NAV_TAKEOFF)]
    path = _path(court_plan)
    assert len(positions) == len(path.points)
    np.testing.assert_allclose(
        [[i.x, i.y] for i in positions], court_plan.field.to_geodetic(path.points), atol=1e-7
    )
    corners = np.array([[positions[k].x, positions[k].y] for k in path.last_of()])
    np.testing.assert_allclose(corners, court_plan.field.to_geodetic(court_plan.waypoints), atol=1e-7)
    assert all(i.frame == mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT for i in positions)


def _path(plan):
    holds = mission_holds(plan, MissionOptions())
    return mission_path(plan.waypoints, plan.spray, plan.altitudes, plan.speed, holds)


def test_sprayer_on_exactly_along_spray_legs(tmp_path, court_plan):
    items = _load(export(court_plan, tmp_path / "m.waypoints"))
    path = _path(court_plan)
    assert _sprayer_state_per_leg(items) == path.spray.tolist()
    # each plan leg as the plan sprays it: the legs from a plan waypoint's last point on
    legs = np.array(_sprayer_state_per_leg(items))[path.last_of()[:-1]]
    assert legs.tolist() == court_plan.spray.tolist()
    # never sprayed while climbing: the sprayer first comes on after the take-off
    takeoff = next(k for k, i in enumerate(items) if i.command == mavlink.MAV_CMD_NAV_TAKEOFF)
    first_on = next(k for k, i in enumerate(items) if i.command == SPRAYER and i.param1 > 0)
    assert first_on > takeoff


def test_geodetic_round_trip_within_a_centimetre(tmp_path, court_plan):
    items = _load(export(court_plan, tmp_path / "m.waypoints"))
    positions = [i for i in items[1:] if i.command in (NAV, mavlink.MAV_CMD_NAV_TAKEOFF)]
    back = court_plan.field.to_local(np.array([[i.x, i.y] for i in positions]))
    assert np.abs(back - _path(court_plan).points).max() < 0.01


def test_a_held_corner_is_a_stop_short_of_it_then_the_corner(court_plan):
    holds = mission_holds(court_plan, MissionOptions())
    path = mission_path(court_plan.waypoints, court_plan.spray, court_plan.altitudes, court_plan.speed, holds)
    inner = np.zeros(len(holds), bool)
    inner[1:-1] = True
    held = np.flatnonzero(inner & (holds > 0))
    final_stop = bool(court_plan.spray[-1])  # landing with the sprayer on: a stop short of it too
    assert len(held) and len(path.points) == len(court_plan.waypoints) + len(held) + final_stop
    for k in held:
        stop, corner = np.flatnonzero(path.waypoint == k)
        assert np.array_equal(path.points[corner], court_plan.waypoints[k])  # the next leg starts on it
        assert path.holds[stop] == holds[k] and path.holds[corner] == 0.0
        approach = court_plan.waypoints[k] - court_plan.waypoints[k - 1]
        back = court_plan.waypoints[k] - path.points[stop]
        cross = approach[0] * back[1] - approach[1] * back[0]
        # short of it along the approach, by at most the overshoot at cruise speed
        assert cross == pytest.approx(0.0, abs=1e-9) and back @ approach > 0
        assert np.hypot(*back) <= AutopilotModel().stop_overshoot * court_plan.speed + 1e-9
        assert path.spray[stop] == court_plan.spray[k - 1]  # the sprayer switches on the corner


def test_corner_holds_at_sharp_sprayed_turns(tmp_path, court_plan):
    items = _load(export(court_plan, tmp_path / "m.waypoints"))
    held = [i for i in items if i.command == NAV and i.param1 > 0]
    assert held and all(i.param1 == 1.0 for i in held)
    none = build_mission(court_plan, MissionOptions(corner_hold=0.0))
    navs = [i for i in none.items if i.command == NAV]
    # only a final stop is held, where the plan lands with the sprayer on
    final = [len(navs) - 2] if court_plan.spray[-1] else []
    assert [k for k, i in enumerate(navs) if i.params[0] > 0] == final


def test_held_heading_for_an_elliptical_sprinkler(ellipse_plan):
    mission = build_mission(ellipse_plan)
    yaw = [i for i in mission.items if i.command == mavlink.MAV_CMD_CONDITION_YAW]
    assert len(yaw) == 1
    assert yaw[0].params[0] == pytest.approx(compass_heading(ellipse_plan.footprint.heading), abs=1e-5)
    px4 = build_mission(ellipse_plan, MissionOptions(firmware="px4", actuator=3))
    assert not any(i.command in (SPRAYER, mavlink.MAV_CMD_CONDITION_YAW) for i in px4.items)
    navs = [i for i in px4.items if i.command == NAV and i.frame == mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT]
    assert all(i.params[3] == pytest.approx(yaw[0].params[0]) for i in navs)
    actuators = [i for i in px4.items if i.command == mavlink.MAV_CMD_DO_SET_ACTUATOR]
    assert actuators and all(i.params[2] in (1.0, -1.0) and math.isnan(i.params[0]) for i in actuators)


def test_px4_mission_reads_back(tmp_path, court_plan):
    path = export(court_plan, tmp_path / "px4.waypoints", MissionOptions(firmware="px4", actuator=2))
    items = _load(path)
    assert _sprayer_state_per_leg(items, "px4") == _path(court_plan).spray.tolist()


def test_rtl_end_action(court_plan):
    mission = build_mission(court_plan, MissionOptions(end_action="rtl"))
    assert mission.items[-1].command == mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH


# keys QGroundControl's loaders require (PlanMasterController, MissionController V2,
# MissionItem, GeoFenceController, QGCFencePolygon, QGCMapPolygon, RallyPointController)
REQUIRED = {
    "plan": {"fileType": str, "version": int, "mission": dict, "geoFence": dict, "rallyPoints": dict},
    "mission": {"version": int, "plannedHomePosition": list, "items": list, "firmwareType": int},
    "item": {"type": str, "frame": int, "command": int, "params": list, "autoContinue": bool},
    "fence": {"version": int, "circles": list, "polygons": list},
    "polygon": {"version": int, "inclusion": bool, "polygon": list},
    "rally": {"version": int, "points": list},
}


def _has_keys(obj, kind):
    for key, kind_type in REQUIRED[kind].items():
        assert key in obj, f"{kind} lacks {key}"
        assert isinstance(obj[key], kind_type), f"{kind}.{key} is {type(obj[key]).__name__}"


def test_qgc_plan_has_every_required_key_and_matches(tmp_path, ellipse_plan):
    path = export(ellipse_plan, tmp_path / "m.plan")
    document = json.loads(path.read_text())
    _has_keys(document, "plan")
    assert document["fileType"] == "Plan" and document["version"] == 1
    mission = document["mission"]
    _has_keys(mission, "mission")
    assert mission["version"] == 2 and mission["firmwareType"] == mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA
    expected = build_mission(ellipse_plan)
    assert len(mission["items"]) == len(expected.items) - 1  # home lives in plannedHomePosition
    for entry, item in zip(mission["items"], expected.items[1:], strict=True):
        _has_keys(entry, "item")
        assert entry["type"] == "SimpleItem" and len(entry["params"]) == 7
        assert (entry["command"], entry["frame"]) == (item.command, item.frame)
        assert entry["params"][4:7] == pytest.approx([item.x, item.y, item.z])
    assert mission["plannedHomePosition"][:2] == pytest.approx(list(expected.home[:2]))
    fence = document["geoFence"]
    _has_keys(fence, "fence")
    assert fence["version"] == 2
    (polygon,) = fence["polygons"]
    _has_keys(polygon, "polygon")
    assert polygon["inclusion"] is True and polygon["version"] == 1
    corners = ellipse_plan.field.to_geodetic(np.asarray(ellipse_plan.field.polygon.exterior.coords)[:-1])
    np.testing.assert_allclose(polygon["polygon"], corners, atol=1e-9)
    _has_keys(document["rallyPoints"], "rally")
    assert document["rallyPoints"]["version"] == 2 and len(document["rallyPoints"]["points"][0]) == 3


def test_fence_files_read_back_in_pymavlink(tmp_path, court_plan):
    fence = mavwp.MissionItemProtocol_Fence()
    fence.load(str(export(court_plan, tmp_path / "m.fence")))
    items = [fence.item(i) for i in range(fence.count())]
    assert items[0].command == mavlink.MAV_CMD_NAV_FENCE_RETURN_POINT
    vertices = items[1:]
    assert all(i.command == mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION for i in vertices)
    assert all(i.param1 == len(vertices) for i in vertices)
    corners = court_plan.field.to_geodetic(np.asarray(court_plan.field.polygon.exterior.coords)[:-1])
    np.testing.assert_allclose([[i.x, i.y] for i in vertices], corners, atol=1e-7)
    legacy = mavwp.MAVFenceLoader()
    assert legacy.load(str(export(court_plan, tmp_path / "m.fen"))) == len(corners) + 2
    points = [(p.lat, p.lng) for p in legacy.points]
    assert points[1] == pytest.approx(points[-1])  # closed polygon after the return point
    assert points[0] == pytest.approx(tuple(court_plan.field.to_geodetic(court_plan.start)[0]), abs=1e-7)


def test_kml_holds_field_path_and_spray_legs(tmp_path, court_plan):
    root = ET.parse(export(court_plan, tmp_path / "m.kml")).getroot()
    ns = {"k": "http://www.opengis.net/kml/2.2"}
    names = [p.find("k:name", ns).text for p in root.iter("{http://www.opengis.net/kml/2.2}Placemark")]
    assert names[:2] == ["field", "eroded field (safe for the vehicle)"]
    assert {"spray legs", "transit legs (sprayer off)", "flight path", "start", "end"} <= set(names)
    path = next(
        p
        for p in root.iter("{http://www.opengis.net/kml/2.2}Placemark")
        if p.find("k:name", ns).text == "flight path"
    )
    text = path.find(".//k:coordinates", ns).text.split()
    lonlatalt = np.array([[float(v) for v in t.split(",")] for t in text])
    np.testing.assert_allclose(
        lonlatalt[:, 1::-1], court_plan.field.to_geodetic(court_plan.waypoints), atol=1e-7
    )
    np.testing.assert_allclose(lonlatalt[:, 2], court_plan.altitudes)


def test_mission_is_refused_for_a_path_that_leaves_the_field(tmp_path):
    triangle = sprayplan.Field.from_geodetic(court_field().to_geodetic(np.array([(0, 0), (40, 0), (14, 33)])))
    plan = sprayplan.plan(triangle, radius=5.0, method="torres")
    with pytest.raises(sprayplan.InputError, match="breach its geofence"):
        export(plan, tmp_path / "t.waypoints")
    assert not (tmp_path / "t.waypoints").exists()
    export(plan, tmp_path / "t.geojson")  # comparing is still possible
    export(plan, tmp_path / "t.kml")


def test_corner_finishing_altitudes_reach_the_mission(tmp_path):
    triangle = sprayplan.Field.from_geodetic(court_field().to_geodetic(np.array([(0, 0), (40, 0), (14, 33)])))
    plan = sprayplan.plan(triangle, radius=5.0, altitude=6.0, corner_altitude=2.0)
    items = _load(export(plan, tmp_path / "c.waypoints"))
    altitudes = {
        round(i.z, 6) for i in items if i.command == NAV and i.frame == mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT
    }
    assert altitudes == {2.0, 6.0}


def _round_field(vertices: int, hole_vertices: int, seed: int) -> sprayplan.Field:
    """A wavy round field (m) drawn with ``vertices`` points, with a round hole of
    ``hole_vertices`` (none when 0), as GIS software draws curves."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 2.0 * np.pi, vertices, endpoint=False)
    radius = 40.0 * (1.0 + 0.15 * np.sin(3 * t + rng.uniform(0, 6.3)))
    shell = np.column_stack([radius * np.cos(t), radius * np.sin(t)])
    holes = []
    if hole_vertices:
        s = np.linspace(0.0, 2.0 * np.pi, hole_vertices, endpoint=False)
        holes = [
            np.column_stack([rng.uniform(-5, 5) + 6.0 * np.cos(s), rng.uniform(-5, 5) + 6.0 * np.sin(s)])
        ]
    return sprayplan.Field.from_local(
        shapely.Polygon(shell, holes), court_field().origin, f"round field of {vertices} vertices"
    )


@settings(deadline=None, max_examples=12)
@given(
    st.integers(0, 2**32 - 1),
    st.integers(90, 600),
    st.sampled_from([("ardupilot", 0), ("ardupilot", 24), ("ardupilot", 256), ("px4", 0)]),
)
def test_the_fence_fits_the_autopilot_inside_the_field_and_round_its_obstacles(seed, vertices, fence_of):
    """ArduPilot refuses a fence of more items than its storage holds (SITL refused the 257 of
    a circle drawn with 256 vertices): the fence written holds at most FENCE_ITEMS_MAX, its
    inclusion inside the field and its exclusions round the holes, within the distance it
    states, a small share of the footprint, so the path keeps its distance from every edge
    (PX4's 64 items hold no such hole besides: that is refused, as the next tests show)."""
    firmware, hole = fence_of
    field = _round_field(vertices, hole, seed)
    plan = sprayplan.plan(field, radius=2.5)
    fence = geofence(plan, firmware)
    assert fence.items <= FENCE_ITEMS_MAX[firmware]
    assert fence.within <= FENCE_TOLERANCE_SHARE * 2.5
    inclusion = shapely.Polygon(field.to_local(fence.inclusion))
    exclusions = [shapely.Polygon(field.to_local(ring)) for ring in fence.exclusions]
    shell = shapely.Polygon(field.polygon.exterior)
    slack = 1e-6  # m: the round trip through degrees
    assert shell.buffer(slack).covers(inclusion)
    assert inclusion.buffer(slack).covers(shell.buffer(-fence.within - slack))
    for ring, exclusion in zip(field.polygon.interiors, exclusions, strict=True):
        hole_polygon = shapely.Polygon(ring)
        assert exclusion.buffer(slack).covers(hole_polygon)
        assert hole_polygon.buffer(fence.within + slack).covers(exclusion)
    path = shapely.LineString(plan.waypoints)
    keep = 2.5 - fence.within - slack
    assert inclusion.buffer(-keep).covers(path)
    assert all(exclusion.distance(path) >= keep for exclusion in exclusions)
    if fence.within == 0:  # fits as drawn: the field's own vertices
        assert len(fence.inclusion) == len(field.polygon.exterior.coords) - 1


def test_a_fitted_fence_reads_back_in_pymavlink_and_the_cli_says_so(tmp_path, capsys):
    from sprayplan.cli import main

    field = _round_field(400, 0, seed=1)
    path = tmp_path / "round.geojson"
    export(sprayplan.plan(field, radius=2.5), path)
    assert main(["plan", str(path), "--radius", "2.5", "--mission", str(tmp_path / "m.fence")]) == 0
    assert re.search(r"note: the fence's 3\d\d vertices were simplified to \d\d \(", capsys.readouterr().out)
    fence = mavwp.MissionItemProtocol_Fence()
    fence.load(str(tmp_path / "m.fence"))
    assert 0 < fence.count() <= FENCE_ITEMS_MAX["ardupilot"]
    vertices = [fence.item(i) for i in range(1, fence.count())]
    assert all(v.param1 == len(vertices) for v in vertices)


def test_a_fence_that_cannot_fit_is_refused_with_what_to_do(tmp_path):
    stars = [shapely.Point(x, y).buffer(1.0, quad_segs=4) for x in range(-30, 31, 10) for y in (-10, 10)]
    field = sprayplan.Field.from_local(
        shapely.box(-40, -20, 40, 20).difference(shapely.union_all(stars)), court_field().origin
    )
    plan = sprayplan.plan(field, radius=2.5)
    with pytest.raises(sprayplan.InputError, match="fence needs .* split the field"):
        export(plan, tmp_path / "m.plan")
    assert not (tmp_path / "m.plan").exists()
