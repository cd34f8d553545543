"""Upload a mission to a vehicle over MAVLink and read it back (pymavlink).

The mission protocol: the ground station sends ``MISSION_COUNT``; the vehicle asks for each
item with ``MISSION_REQUEST_INT`` (or the older ``MISSION_REQUEST``) and the station answers
with ``MISSION_ITEM_INT``; the vehicle ends with ``MISSION_ACK``. Any message may be lost
in either direction: while nothing was asked yet the station sends the count again; after
that it answers whatever the vehicle asks (again), and on silence sends the item last asked
for once more, giving up after ``retries`` silent timeouts in a row; ArduPilot answers an item
out of order with ``MAV_MISSION_INVALID_SEQUENCE`` and asks again, which is not a refusal,
and one that comes after the transfer ended (its acknowledgement lost) with
``MAV_MISSION_ERROR``, which leaves the read-back to decide. When every item was
asked for and sent but the acknowledgement never came, the read-back decides. Read-back runs
the protocol the other way (``MISSION_REQUEST_LIST``, ``MISSION_COUNT``, a
``MISSION_REQUEST_INT`` per item, ``MISSION_ACK``) and compares every item with what the
vehicle keeps of it (:mod:`sprayplan.vehicle.readback`).

Right after boot ArduPilot answers ``MAV_MISSION_NO_SPACE`` while its mission storage
initialises; the upload then says so, waits and tries again for up to ``start_timeout``
seconds before reporting the storage as full.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from ..errors import SprayplanError
from .mavlink import mavlink, mavutil
from .mission import MissionItem
from .readback import difference


class UploadError(SprayplanError):
    """The vehicle did not take the mission (no answer, rejected, or read back different)."""


@dataclass(frozen=True)
class Link:
    """Protocol timing: seconds to wait for each answer, silent timeouts tolerated in a row,
    seconds to wait for the first heartbeat, and for a vehicle still starting to take
    missions."""

    timeout: float = 1.0
    retries: int = 5
    heartbeat_timeout: float = 5.0
    start_timeout: float = 30.0


def _item_message(item: MissionItem, seq: int, target: tuple[int, int], mission_type: int):
    x, y = item.int_coordinates()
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
    ``tcp:HOST:PORT``, a serial device) and wait for the vehicle's heartbeat. The
    connection's ``ardupilot`` attribute says whether the vehicle runs ArduPilot."""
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
            connection.ardupilot = message.autopilot == mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA
            return connection
    connection.close()
    raise UploadError(
        f"no vehicle answered on {address} within {link.heartbeat_timeout:g} s; check the link, the "
        "address and that the autopilot is powered"
    )


class _StillStarting(Exception):
    """The vehicle answered MAV_MISSION_NO_SPACE: its storage may not be ready yet."""


def _send_once(connection, items, mission_type, link, progress) -> str | None:
    """One upload attempt; ``None`` when the vehicle acknowledged it, else why the read-back
    must decide: every item went out but the acknowledgement was lost, or the vehicle
    answered ``MAV_MISSION_ERROR`` after the last item (``"MAV_MISSION_ERROR"``)."""
    target = (connection.target_system, connection.target_component)
    count = len(items)
    connection.mav.mission_count_send(*target, count, mission_type)
    requested: set[int] = set()
    last_asked = None
    silent = 0
    wanted = ["MISSION_REQUEST_INT", "MISSION_REQUEST", "MISSION_ACK"]  # pymavlink wants a list
    while True:
        message = connection.recv_match(type=wanted, blocking=True, timeout=link.timeout)
        if message is None:
            silent += 1
            if silent > link.retries:
                if len(requested) == count:
                    return "no acknowledgement"
                raise UploadError(
                    f"the vehicle stopped answering after {len(requested)} of {count} items "
                    f"({link.retries} timeouts of {link.timeout:g} s)"
                )
            if last_asked is None:
                connection.mav.mission_count_send(*target, count, mission_type)
            else:  # the item, or the vehicle's next request, was lost
                connection.mav.send(_item_message(items[last_asked], last_asked, target, mission_type))
            continue
        if getattr(message, "mission_type", mission_type) != mission_type:
            continue
        if message.get_srcSystem() != target[0]:
            continue
        silent = 0
        if message.get_type() == "MISSION_ACK":
            if message.type == mavlink.MAV_MISSION_ACCEPTED and len(requested) == count:
                return None
            if message.type == mavlink.MAV_MISSION_ACCEPTED:
                continue  # an acknowledgement of something earlier
            if message.type == mavlink.MAV_MISSION_INVALID_SEQUENCE:
                continue  # an item came out of order (one was lost or sent twice): it asks again
            if message.type == mavlink.MAV_MISSION_ERROR and len(requested) == count:
                return "MAV_MISSION_ERROR"  # a refusal, or an item re-sent after the end
            if message.type == mavlink.MAV_MISSION_NO_SPACE and not requested:
                raise _StillStarting
            name = mavlink.enums["MAV_MISSION_RESULT"][message.type].name
            raise UploadError(f"the vehicle rejected the mission: {name}")
        seq = message.seq
        if not 0 <= seq < count:
            raise UploadError(f"the vehicle asked for item {seq} of a {count}-item mission")
        connection.mav.send(_item_message(items[seq], seq, target, mission_type))
        last_asked = seq
        if seq not in requested:
            requested.add(seq)
            if progress:
                progress(len(requested), count)


def send_items(
    connection,
    items: Sequence[MissionItem],
    mission_type: int,
    link: Link = Link(),
    progress: Callable[[int, int], None] | None = None,
    note: Callable[[str], None] | None = None,
) -> str | None:
    """Upload ``items`` (``mission_type``: mission, fence or rally) over an open connection,
    waiting while the vehicle is still starting (``note`` is told so). Returns ``None`` when
    the vehicle acknowledged the upload, else why only the read-back can tell
    (:func:`_send_once`)."""
    deadline = time.monotonic() + link.start_timeout
    said = False
    while True:
        try:
            return _send_once(connection, items, mission_type, link, progress)
        except _StillStarting:
            if time.monotonic() > deadline:
                raise UploadError(
                    f"the vehicle has no room for {len(items)} items (MAV_MISSION_NO_SPACE for "
                    f"{link.start_timeout:g} s): its mission storage is full or failed; shorten the "
                    "mission, or check the autopilot's storage"
                ) from None
            if note and not said:
                note(
                    "the vehicle answered MAV_MISSION_NO_SPACE: its mission storage is still starting; "
                    f"waiting up to {link.start_timeout:g} s"
                )
                said = True
            time.sleep(min(1.0, link.timeout))


def receive_items(connection, mission_type: int, link: Link = Link()) -> list:
    """Download the vehicle's items of ``mission_type`` as ``MISSION_ITEM_INT`` messages,
    asking again for whatever is lost (``retries`` timeouts in a row per message)."""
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
            deadline = time.monotonic() + link.timeout
            message = None
            while message is None and time.monotonic() < deadline:
                answer = connection.recv_match(
                    type="MISSION_ITEM_INT", blocking=True, timeout=max(deadline - time.monotonic(), 0.0)
                )
                if answer is not None and answer.seq == seq and answer.mission_type == mission_type:
                    message = answer
            if message is not None:
                received.append(message)
                break
        else:
            raise UploadError(f"item {seq} of {count} never came back during read-back")
    connection.mav.mission_ack_send(*target, mavlink.MAV_MISSION_ACCEPTED, mission_type)
    return received


def verify(items: Sequence[MissionItem], back: Sequence, mission_type: int, ardupilot: bool) -> None:
    """Raise :class:`UploadError` naming the first item the vehicle does not hold as sent
    (as it keeps such an item; item 0 of a mission, home, is the vehicle's own)."""
    kind = _kind(mission_type)
    if len(back) != len(items):
        raise UploadError(f"read-back: the vehicle holds {len(back)} {kind} items, {len(items)} were sent")
    for seq, (item, message) in enumerate(zip(items, back, strict=True)):
        if seq == 0 and mission_type == mavlink.MAV_MISSION_TYPE_MISSION:
            continue
        problem = difference(item, message, mission_type, ardupilot, seq)
        if problem:
            raise UploadError(f"read-back of the {kind}: {problem}")


def _kind(mission_type: int) -> str:
    return mavlink.enums["MAV_MISSION_TYPE"][mission_type].name.replace("MAV_MISSION_TYPE_", "").lower()


def current_item(address: str, link: Link = Link()) -> int:
    """The mission item the vehicle at ``address`` is flying to, or last flew to
    (``MISSION_CURRENT``, asked for with ``MAV_CMD_REQUEST_MESSAGE``)."""
    connection = connect(address, link)
    try:
        for _ in range(link.retries + 1):
            connection.mav.command_long_send(
                connection.target_system,
                connection.target_component,
                mavlink.MAV_CMD_REQUEST_MESSAGE,
                0,
                mavlink.MAVLINK_MSG_ID_MISSION_CURRENT,
                0,
                0,
                0,
                0,
                0,
                0,
            )
            message = connection.recv_match(type="MISSION_CURRENT", blocking=True, timeout=link.timeout)
            if message is not None:
                return int(message.seq)
    finally:
        connection.close()
    raise UploadError(
        f"the vehicle on {address} did not say which mission item it is at (no MISSION_CURRENT)"
    )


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
            kind = _kind(mission_type)
            unacknowledged = send_items(
                connection,
                items,
                mission_type,
                link,
                (lambda done, total, kind=kind: progress(f"{kind}: {done}/{total}")) if progress else None,
                progress,
            )
            try:
                verify(
                    items, receive_items(connection, mission_type, link), mission_type, connection.ardupilot
                )
            except UploadError as exc:
                if unacknowledged and unacknowledged.startswith("MAV_MISSION_"):
                    raise UploadError(f"the vehicle rejected the {kind}: {unacknowledged} ({exc})") from None
                raise
            if progress:
                progress(f"{kind}: {len(items)} items uploaded and verified")
    finally:
        connection.close()
