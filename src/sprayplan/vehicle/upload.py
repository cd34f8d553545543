"""Upload a mission to a vehicle over MAVLink and read it back (pymavlink).

The mission protocol: the ground station sends ``MISSION_COUNT``; the vehicle asks for each
item with ``MISSION_REQUEST_INT`` (or the older ``MISSION_REQUEST``) and the station answers
with ``MISSION_ITEM_INT``; the vehicle ends with ``MISSION_ACK``. A request or an item may
be lost: the station re-sends the count while nothing was asked yet and otherwise answers
again whatever the vehicle asks again, giving up after ``retries`` silent timeouts. Read-back
runs the protocol the other way (``MISSION_REQUEST_LIST``, ``MISSION_COUNT``, a
``MISSION_REQUEST_INT`` per item, ``MISSION_ACK``) and compares every item.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from ..errors import SprayplanError
from .mavlink import mavlink, mavutil
from .mission import MissionItem

GLOBAL_FRAMES = {
    mavlink.MAV_FRAME_GLOBAL,
    mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT,
    mavlink.MAV_FRAME_GLOBAL_INT,
    mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
    mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT,
}


class UploadError(SprayplanError):
    """The vehicle did not take the mission (no answer, rejected, or read back different)."""


@dataclass(frozen=True)
class Link:
    """Protocol timing: seconds to wait for each answer and silent timeouts tolerated."""

    timeout: float = 1.0
    retries: int = 5
    heartbeat_timeout: float = 5.0


def _int_coordinates(item: MissionItem) -> tuple[int, int]:
    if item.frame in GLOBAL_FRAMES:
        return int(round(item.x * 1e7)), int(round(item.y * 1e7))
    if not (math.isfinite(item.x) and math.isfinite(item.y)):
        raise UploadError(
            f"item (command {item.command}) has a non-finite param5/param6, which MISSION_ITEM_INT "
            "cannot carry; for a PX4 pump choose an actuator 1..4, or load the .plan in QGroundControl"
        )
    return int(round(item.x)), int(round(item.y))


def _item_message(item: MissionItem, seq: int, target: tuple[int, int], mission_type: int):
    x, y = _int_coordinates(item)
    params = [p if math.isfinite(p) else math.nan for p in item.params]
    return mavlink.MAVLink_mission_item_int_message(
        target[0],
        target[1],
        seq,
        item.frame,
        item.command,
        item.current,
        item.autocontinue,
        *params,
        x,
        y,
        float(item.z),
        mission_type,
    )


def connect(address: str, link: Link = Link()):
    """Open ``address`` (a pymavlink connection string: ``udpout:HOST:PORT``, ``udpin:...``,
    ``tcp:HOST:PORT``, a serial device) and wait for the vehicle's heartbeat."""
    try:
        connection = mavutil.mavlink_connection(
            address, source_system=255, source_component=190, autoreconnect=False
        )
    except Exception as exc:  # pymavlink raises bare OSErrors and others for bad addresses
        raise UploadError(f"cannot open {address}: {exc}") from None
    deadline = time.monotonic() + link.heartbeat_timeout
    while time.monotonic() < deadline:
        connection.mav.heartbeat_send(mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0)
        message = connection.recv_match(type="HEARTBEAT", blocking=True, timeout=0.5)
        if message is not None and message.type != mavlink.MAV_TYPE_GCS:
            connection.target_system = message.get_srcSystem()
            connection.target_component = message.get_srcComponent()
            return connection
    connection.close()
    raise UploadError(
        f"no vehicle answered on {address} within {link.heartbeat_timeout:g} s; check the link, the "
        "address and that the autopilot is powered"
    )


def send_items(
    connection,
    items: Sequence[MissionItem],
    mission_type: int,
    link: Link = Link(),
    progress: Callable[[int, int], None] | None = None,
) -> None:
    """Upload ``items`` (``mission_type``: mission, fence or rally) over an open connection."""
    target = (connection.target_system, connection.target_component)
    count = len(items)
    connection.mav.mission_count_send(*target, count, mission_type)
    requested: set[int] = set()
    silent = 0
    wanted = ["MISSION_REQUEST_INT", "MISSION_REQUEST", "MISSION_ACK"]  # pymavlink wants a list
    while True:
        message = connection.recv_match(type=wanted, blocking=True, timeout=link.timeout)
        if message is None:
            silent += 1
            if silent > link.retries:
                raise UploadError(
                    f"the vehicle stopped answering after {len(requested)} of {count} items "
                    f"({link.retries} timeouts of {link.timeout:g} s)"
                )
            if not requested:
                connection.mav.mission_count_send(*target, count, mission_type)
            continue
        if getattr(message, "mission_type", mission_type) != mission_type:
            continue
        silent = 0
        if message.get_type() == "MISSION_ACK":
            if message.type == mavlink.MAV_MISSION_ACCEPTED and len(requested) == count:
                return
            if message.type == mavlink.MAV_MISSION_ACCEPTED:
                continue  # an acknowledgement of something earlier
            name = mavlink.enums["MAV_MISSION_RESULT"][message.type].name
            raise UploadError(f"the vehicle rejected the mission: {name}")
        seq = message.seq
        if not 0 <= seq < count:
            raise UploadError(f"the vehicle asked for item {seq} of a {count}-item mission")
        connection.mav.send(_item_message(items[seq], seq, target, mission_type))
        if seq not in requested:
            requested.add(seq)
            if progress:
                progress(len(requested), count)


def receive_items(connection, mission_type: int, link: Link = Link()) -> list:
    """Download the vehicle's items of ``mission_type`` as ``MISSION_ITEM_INT`` messages."""
    target = (connection.target_system, connection.target_component)
    count = None
    for _ in range(link.retries + 1):
        connection.mav.mission_request_list_send(*target, mission_type)
        message = connection.recv_match(type="MISSION_COUNT", blocking=True, timeout=link.timeout)
        if message is not None and getattr(message, "mission_type", mission_type) == mission_type:
            count = message.count
            break
    if count is None:
        raise UploadError("the vehicle did not say how many items it holds (no MISSION_COUNT)")
    received = []
    for seq in range(count):
        for _ in range(link.retries + 1):
            connection.mav.mission_request_int_send(*target, seq, mission_type)
            message = connection.recv_match(type="MISSION_ITEM_INT", blocking=True, timeout=link.timeout)
            if message is not None and message.seq == seq:
                received.append(message)
                break
        else:
            raise UploadError(f"item {seq} of {count} never came back during read-back")
    connection.mav.mission_ack_send(*target, mavlink.MAV_MISSION_ACCEPTED, mission_type)
    return received


def _differs(item: MissionItem, message, seq: int) -> str | None:
    x, y = _int_coordinates(item)
    checks = [
        ("command", item.command, message.command),
        ("frame", item.frame, message.frame),
        ("x", x, message.x),
        ("y", y, message.y),
    ]
    for name, mine, theirs in checks:
        if mine != theirs:
            return f"item {seq}: {name} {theirs} on the vehicle, {mine} sent"
    params = [*item.params, item.z]
    theirs = [message.param1, message.param2, message.param3, message.param4, message.z]
    for k, (a, b) in enumerate(zip(params, theirs, strict=True)):
        if not (math.isnan(a) and math.isnan(b)) and not math.isclose(a, b, rel_tol=1e-6, abs_tol=1e-4):
            return f"item {seq}: param {k + 1 if k < 4 else 7} {b} on the vehicle, {a} sent"
    return None


def upload(
    address: str,
    missions: Sequence[tuple[int, Sequence[MissionItem]]],
    link: Link = Link(),
    progress: Callable[[str], None] | None = None,
) -> None:
    """Upload and verify each ``(mission_type, items)`` on the vehicle at ``address``."""
    connection = connect(address, link)
    try:
        for mission_type, items in missions:
            kind = (
                mavlink.enums["MAV_MISSION_TYPE"][mission_type].name.replace("MAV_MISSION_TYPE_", "").lower()
            )
            send_items(
                connection,
                items,
                mission_type,
                link,
                (lambda done, total, kind=kind: progress(f"{kind}: {done}/{total}")) if progress else None,
            )
            back = receive_items(connection, mission_type, link)
            if len(back) != len(items):
                raise UploadError(
                    f"read-back: the vehicle holds {len(back)} {kind} items, {len(items)} were sent"
                )
            for seq, (item, message) in enumerate(zip(items, back, strict=True)):
                if seq == 0 and mission_type == mavlink.MAV_MISSION_TYPE_MISSION:
                    continue  # item 0 is home, which the autopilot replaces with its own
                problem = _differs(item, message, seq)
                if problem:
                    raise UploadError(f"read-back of the {kind}: {problem}")
            if progress:
                progress(f"{kind}: {len(items)} items uploaded and verified")
    finally:
        connection.close()
