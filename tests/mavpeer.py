"""An in-process vehicle that speaks the MAVLink mission protocol on loopback UDP.

It answers heartbeats, takes uploads (asking for each item with MISSION_REQUEST_INT,
re-asking after a timeout, optionally "losing" one request the first time), acknowledges,
and serves read-back (MISSION_REQUEST_LIST / MISSION_REQUEST_INT). It replaces item 0 of a
mission with its own home, as ArduPilot does.
"""

from __future__ import annotations

import contextlib
import socket
import threading
import time

from sprayplan.vehicle.mavlink import mavlink, mavutil


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class FakeVehicle(threading.Thread):
    def __init__(
        self, port: int, lose_request: int | None = None, reject: int | None = None, resend_after: float = 0.3
    ) -> None:
        super().__init__(daemon=True)
        self.port = port
        self.lose_request = lose_request
        self.reject = reject
        self.resend_after = resend_after
        self.stores: dict[int, list] = {}
        self.requests_sent: list[int] = []
        self._halt = threading.Event()
        self._ready = threading.Event()

    def run(self) -> None:
        conn = mavutil.mavlink_connection(f"udpin:127.0.0.1:{self.port}", source_system=1, source_component=1)
        self._ready.set()
        upload = None  # (mission_type, count, items, next_seq, last_request_time)
        lost = False
        last_heartbeat = 0.0
        while not self._halt.is_set():
            now = time.monotonic()
            if now - last_heartbeat > 0.2:  # udpin answers whoever spoke last; silent before that
                with contextlib.suppress(OSError):
                    conn.mav.heartbeat_send(
                        mavlink.MAV_TYPE_QUADROTOR, mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA, 0, 0, 0
                    )
                last_heartbeat = now
            msg = conn.recv_match(blocking=True, timeout=0.05)
            if upload is not None and now - upload[4] > self.resend_after and upload[3] < upload[1]:
                self._request(conn, upload[3], upload[0])  # the station's item never came: ask again
                upload = (*upload[:4], now)
            if msg is None:
                continue
            kind = msg.get_type()
            src = (msg.get_srcSystem(), msg.get_srcComponent())
            if kind == "MISSION_COUNT":
                upload = (msg.mission_type, msg.count, [None] * msg.count, 0, time.monotonic())
                if self.reject is not None:
                    conn.mav.mission_ack_send(*src, self.reject, msg.mission_type)
                    upload = None
                    continue
                self._request(conn, 0, msg.mission_type)
            elif kind == "MISSION_ITEM_INT" and upload is not None and msg.mission_type == upload[0]:
                mission_type, count, items, expected, _ = upload
                if msg.seq != expected:
                    continue
                items[msg.seq] = msg
                expected += 1
                if expected == count:
                    if mission_type == mavlink.MAV_MISSION_TYPE_MISSION:
                        home = items[0]
                        home.x, home.y = home.x + 1234, home.y - 4321  # the vehicle's own home
                    self.stores[mission_type] = items
                    conn.mav.mission_ack_send(*src, mavlink.MAV_MISSION_ACCEPTED, mission_type)
                    upload = None
                    continue
                upload = (mission_type, count, items, expected, time.monotonic())
                if self.lose_request == expected and not lost:
                    lost = True  # this request is "lost": only the timeout re-sends it
                    continue
                self._request(conn, expected, mission_type)
            elif kind == "MISSION_REQUEST_LIST":
                items = self.stores.get(msg.mission_type, [])
                conn.mav.mission_count_send(*src, len(items), msg.mission_type)
            elif kind == "MISSION_REQUEST_INT":
                items = self.stores.get(msg.mission_type, [])
                if msg.seq < len(items):
                    item = items[msg.seq]
                    conn.mav.mission_item_int_send(
                        *src,
                        item.seq,
                        item.frame,
                        item.command,
                        item.current,
                        item.autocontinue,
                        item.param1,
                        item.param2,
                        item.param3,
                        item.param4,
                        item.x,
                        item.y,
                        item.z,
                        item.mission_type,
                    )
        conn.close()

    def _request(self, conn, seq: int, mission_type: int) -> None:
        self.requests_sent.append(seq)
        conn.mav.mission_request_int_send(255, 190, seq, mission_type)

    def start_and_wait(self) -> FakeVehicle:
        self.start()
        self._ready.wait(5)
        return self

    def stop(self) -> None:
        self._halt.set()
        self.join(5)
