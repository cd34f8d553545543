"""ArduCopter SITL for the tests: start a vehicle, set its parameters, fly, record, stop.

The binary is ``../shared/sitl/arducopter`` from the project's root (``SPRAYPLAN_SITL``
names another); tests that need it are marked ``sitl`` and skip, saying so, where it is
absent. Every vehicle runs in its own scratch directory on its own instance (MAVLink on
TCP 5760 + 10 N, SERIAL1 on 5762 + 10 N), at ``--speedup`` 10, and is stopped by its
process id. The monitor connection (SERIAL0) requests the messages a flight is judged by;
missions go up through SERIAL1 with ``sprayplan upload``, exactly as a user sends them.
"""

from __future__ import annotations

import contextlib
import fcntl
import itertools
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from sprayplan.vehicle.mavlink import mavlink, mavutil

ROOT = Path(__file__).resolve().parents[1]
SITL_DIR = Path(os.environ.get("SPRAYPLAN_SITL", ROOT.parent / "shared" / "sitl"))
BINARY = SITL_DIR / "arducopter"
DEFAULTS = SITL_DIR / "copter.parm"
SPEEDUP = 10
PUMP_SERVO = 9
HOME = (19.467468, -99.193345, 2240.0)  # the paper's court, Mexico City (m above sea level)

SPRAYER_DEFAULTS = {
    "SPRAY_ENABLE": 1,  # read at boot: set in a defaults file, not over MAVLink
    f"SERVO{PUMP_SERVO}_FUNCTION": 22,  # sprayer pump
    "SPRAY_PUMP_RATE": 10,
    "SPRAY_SPEED_MIN": 100,
}


def available() -> bool:
    return BINARY.is_file() and os.access(BINARY, os.X_OK)


def why_missing() -> str:
    return f"ArduCopter SITL is not at {BINARY} (set SPRAYPLAN_SITL to its folder)"


_instances = itertools.count(int(os.environ.get("SPRAYPLAN_SITL_FIRST_INSTANCE", "3")))
_LOCKS = Path(tempfile.gettempdir())


def _port_free(port: int) -> bool:
    with socket.socket() as s:
        try:
            s.bind(("127.0.0.1", port))
        except OSError:
            return False
        return True


def _reserve_instance():
    """An instance number whose ports are free, and the open lock file that reserves it
    against other processes starting vehicles at the same time."""
    for instance in _instances:
        lock = open(_LOCKS / f"sprayplan-sitl-{instance}.lock", "w")  # noqa: SIM115 (held while flying)
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            lock.close()
            continue
        if all(_port_free(5760 + 10 * instance + k) for k in (0, 2, 3)):
            return instance, lock
        lock.close()
    raise RuntimeError("unreachable")


@dataclass
class Telemetry:
    """What the monitor saw: positions (sim s, lat, lon, m above home, ground speed m/s,
    heading deg from north), the pump's PWM (sim s, us), flight modes and texts."""

    positions: list = field(default_factory=list)
    pump: list = field(default_factory=list)
    motors: list = field(default_factory=list)  # (sim s, motor 1 PWM us): 1000 once disarmed
    modes: list = field(default_factory=list)
    texts: list = field(default_factory=list)
    mission_seq: list = field(default_factory=list)
    fence_breaches: int = 0

    def disarmed_at(self) -> float:
        """When the motors stopped (s): the last time motor 1 ran above its disarmed PWM."""
        motors = np.array(self.motors, float).reshape(-1, 2)
        running = np.flatnonzero(motors[:, 1] > 1000)
        return (
            float(motors[running[-1] + 1, 0])
            if len(running) and running[-1] + 1 < len(motors)
            else float(motors[-1, 0])
        )

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        return np.array(self.positions, float).reshape(-1, 6), np.array(self.pump, float).reshape(-1, 2)


class Vehicle:
    """One SITL copter: ``start()``, ``wait_ready()``, ``fly_mission()``, ``stop()``."""

    def __init__(
        self, workdir: Path, params: dict | None = None, home=HOME, speedup: int = SPEEDUP, scripts=()
    ):
        self.instance, self._lock = _reserve_instance()
        self.workdir = Path(workdir)
        self.workdir.mkdir(parents=True, exist_ok=True)
        self.home = home
        self.speedup = speedup
        self.boot_params = {**SPRAYER_DEFAULTS, **(params or {})}
        self.scripts = [Path(p) for p in scripts]  # Lua scripts, run with SCR_ENABLE 1
        if self.scripts:
            self.boot_params["SCR_ENABLE"] = 1
        self.process: subprocess.Popen | None = None
        self.link = None
        self.boot_ms = 0
        self.texts: list[tuple[int, str]] = []
        self.started = 0.0

    @property
    def port(self) -> int:
        return 5760 + 10 * self.instance

    @property
    def upload_address(self) -> str:
        return f"tcp:127.0.0.1:{self.port + 2}"

    def start(self) -> Vehicle:
        extra = self.workdir / "test.parm"
        extra.write_text("".join(f"{k} {v}\n" for k, v in self.boot_params.items()))
        binary = self.workdir / "arducopter"
        shutil.copy(BINARY, binary)
        if self.scripts:
            (self.workdir / "scripts").mkdir(exist_ok=True)
            for script in self.scripts:
                shutil.copy(script, self.workdir / "scripts" / script.name)
        lat, lon, alt = self.home
        command = [
            str(binary),
            "--model",
            "quad",
            "--speedup",
            str(self.speedup),
            f"-I{self.instance}",
            "--home",
            f"{lat},{lon},{alt},0",
            "--defaults",
            f"{DEFAULTS},{extra}",
            "-w",
        ]
        log = open(self.workdir / "arducopter.log", "wb")  # noqa: SIM115 (lives as long as the process)
        self.process = subprocess.Popen(command, cwd=self.workdir, stdout=log, stderr=subprocess.STDOUT)
        deadline = time.monotonic() + 20
        while _port_free(self.port):
            if self.process.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError(
                    f"SITL did not start: {(self.workdir / 'arducopter.log').read_text()[-500:]}"
                )
            time.sleep(0.05)
        self.link = mavutil.mavlink_connection(
            f"tcp:127.0.0.1:{self.port}", source_system=250, source_component=191, autoreconnect=False
        )
        self.link.wait_heartbeat(timeout=30)
        for message, hz in (
            (mavlink.MAVLINK_MSG_ID_SYS_STATUS, 2),
            (mavlink.MAVLINK_MSG_ID_SYSTEM_TIME, 50),  # the clock every other message is read by
            (mavlink.MAVLINK_MSG_ID_GLOBAL_POSITION_INT, 10),
            (mavlink.MAVLINK_MSG_ID_SERVO_OUTPUT_RAW, 10),
            (mavlink.MAVLINK_MSG_ID_MISSION_CURRENT, 10),
            (mavlink.MAVLINK_MSG_ID_EKF_STATUS_REPORT, 2),
            (mavlink.MAVLINK_MSG_ID_GPS_RAW_INT, 2),
            (mavlink.MAVLINK_MSG_ID_FENCE_STATUS, 2),
        ):
            # intervals are in simulated time
            self.command(mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, message, 1e6 / hz, wait=False)
        return self

    def stop(self) -> None:
        if self.link is not None:
            with contextlib.suppress(Exception):
                self.link.close()
        if self.process is not None and self.process.poll() is None:
            self.process.kill()  # by its process id: nothing else is signalled
            self.process.wait(10)
        self._lock.close()

    def __enter__(self) -> Vehicle:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()

    def _messages(self, timeout: float):
        message = self.link.recv_match(blocking=True, timeout=timeout)
        if message is not None and message.get_type() == "SYSTEM_TIME":
            self.boot_ms = message.time_boot_ms
        elif message is not None and message.get_type() == "STATUSTEXT":
            self.texts.append((self.boot_ms, message.text))
        return message

    def command(self, command: int, *params: float, wait: bool = True, timeout: float = 5.0) -> int | None:
        """Send ``COMMAND_LONG``; with ``wait``, its result (``MAV_RESULT``)."""
        padded = [*params, *[0.0] * (7 - len(params))]
        self.link.mav.command_long_send(
            self.link.target_system, self.link.target_component, command, 0, *padded
        )
        if not wait:
            return None
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            message = self._messages(0.5)
            if message is not None and message.get_type() == "COMMAND_ACK" and message.command == command:
                return message.result
        return None

    def set_params(self, params: dict[str, float], timeout: float = 10.0) -> None:
        """Set parameters over MAVLink, each until the vehicle echoes the new value."""
        for name, value in params.items():
            deadline = time.monotonic() + timeout
            while True:
                self.link.mav.param_set_send(
                    self.link.target_system,
                    self.link.target_component,
                    name.encode(),
                    float(value),
                    mavlink.MAV_PARAM_TYPE_REAL32,
                )
                echo = self.link.recv_match(type="PARAM_VALUE", blocking=True, timeout=1.0)
                if echo is not None and echo.param_id == name and abs(echo.param_value - value) < 1e-4:
                    break
                if time.monotonic() > deadline:
                    raise RuntimeError(f"SITL did not take {name} = {value}")

    def wait_ready(self, timeout: float = 90.0) -> None:
        """Until the EKF has an absolute position and GPS a 3D fix (wall-clock ``timeout``)."""
        needed = mavlink.EKF_POS_HORIZ_ABS | mavlink.EKF_VELOCITY_HORIZ
        ekf = gps = False
        deadline = time.monotonic() + timeout
        while not (ekf and gps):
            if time.monotonic() > deadline:
                raise RuntimeError("SITL never got a position estimate")
            message = self._messages(1.0)
            if message is None:
                continue
            if message.get_type() == "EKF_STATUS_REPORT":
                ekf = message.flags & needed == needed and not message.flags & mavlink.EKF_UNINITIALIZED
            elif message.get_type() == "GPS_RAW_INT":
                gps = message.fix_type >= 3

    def run(self, command: list[str], timeout: float = 300.0) -> subprocess.CompletedProcess:
        """Run ``command`` while reading the monitor link: SITL blocks on a link whose
        socket is full, so an unread monitor link would stall the vehicle (and every other
        link) after some seconds."""
        with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
            process = subprocess.Popen(command, stdout=out, stderr=err, text=True)
            deadline = time.monotonic() + timeout
            while process.poll() is None:
                if time.monotonic() > deadline:
                    process.kill()
                    process.wait()
                    raise subprocess.TimeoutExpired(command, timeout)
                self._messages(0.05)
            out.seek(0)
            err.seek(0)
            return subprocess.CompletedProcess(command, process.returncode, out.read(), err.read())

    def set_mode(self, name: str) -> None:
        self.link.set_mode(self.link.mode_mapping()[name])

    def arm_and_start(self, timeout: float = 60.0) -> None:
        """Arm in GUIDED on the ground, switch to AUTO and start the mission (its
        NAV_TAKEOFF climbs); retries while arming checks are still failing."""
        deadline = time.monotonic() + timeout
        while True:
            self.set_mode("GUIDED")
            if self.command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1) == mavlink.MAV_RESULT_ACCEPTED:
                break
            if time.monotonic() > deadline:
                raise RuntimeError(f"SITL refused to arm: {self.texts_since(0)[-3:]}")
            time.sleep(1.0)
        self.set_mode("AUTO")
        result = self.command(mavlink.MAV_CMD_MISSION_START, 0, 0)
        if result != mavlink.MAV_RESULT_ACCEPTED:
            raise RuntimeError(f"SITL refused MISSION_START (result {result})")
        self.started = self.boot_ms / 1000.0  # the mission's clock starts here (s)

    def _drain(self, track: Telemetry, seconds: float) -> None:
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            message = self._messages(0.1)
            if message is not None and message.get_type() == "SERVO_OUTPUT_RAW":
                track.motors.append((message.time_usec / 1e6, message.servo1_raw))

    def texts_since(self, boot_ms: int) -> list[str]:
        return [text for ms, text in self.texts if ms >= boot_ms]

    def record(self, until_disarmed: bool = True, timeout: float = 600.0, on_sample=None) -> Telemetry:
        """Record the flight until the vehicle disarms (or ``timeout`` wall seconds pass).
        ``on_sample(track)`` is called after each position, to inject faults."""
        track = Telemetry()
        mode_names = {v: k for k, v in self.link.mode_mapping().items()}
        deadline = time.monotonic() + timeout
        airborne = False
        while time.monotonic() < deadline:
            message = self._messages(5.0)
            if message is None:
                raise RuntimeError("SITL went silent during the flight")
            kind = message.get_type()
            if kind == "GLOBAL_POSITION_INT":
                speed = float(np.hypot(message.vx, message.vy)) / 100.0
                track.positions.append(
                    (
                        message.time_boot_ms / 1000.0,
                        message.lat / 1e7,
                        message.lon / 1e7,
                        message.relative_alt / 1000.0,
                        speed,
                        message.hdg / 100.0,
                    )
                )
                airborne = airborne or message.relative_alt > 1000
                if on_sample is not None:
                    on_sample(track)
            elif kind == "SERVO_OUTPUT_RAW":
                track.pump.append((message.time_usec / 1e6, getattr(message, f"servo{PUMP_SERVO}_raw")))
                track.motors.append((message.time_usec / 1e6, message.servo1_raw))
            elif kind == "HEARTBEAT" and message.get_srcComponent() == 1:
                name = mode_names.get(message.custom_mode, str(message.custom_mode))
                if not track.modes or track.modes[-1][1] != name:
                    track.modes.append((self.boot_ms / 1000.0, name))
                armed = bool(message.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED)
                if until_disarmed and airborne and not armed:
                    self._drain(track, 0.3)  # the motors' last samples
                    return track
            elif kind == "MISSION_CURRENT":
                if not track.mission_seq or track.mission_seq[-1][1] != message.seq:
                    track.mission_seq.append((self.boot_ms / 1000.0, message.seq))
            elif kind == "FENCE_STATUS":
                track.fence_breaches = max(track.fence_breaches, message.breach_count)
            elif kind == "STATUSTEXT":
                track.texts.append((self.boot_ms / 1000.0, message.text))
            elif kind == "FENCE_STATUS" and message.breach_status:
                track.fence_breaches = max(track.fence_breaches, 1)
        raise RuntimeError(f"the flight did not end within {timeout:g} s (wall)")


PUMP_OFF_PWM = 1100  # SERVOn_MIN: the pump's output when it does not run


class BatteryFailsafe:
    """An ``on_sample`` callback for :meth:`Vehicle.record`: once the mission has run
    ``after_s`` seconds and the pump is running, the simulated battery sags to ``volts``,
    below ``BATT_LOW_VOLT`` of :attr:`PARAMS` (whose low-battery action is RTL);
    ``fired`` is when (s, the vehicle's clock)."""

    PARAMS = {"BATT_LOW_VOLT": 10.5, "BATT_FS_LOW_ACT": 2, "BATT_LOW_TIMER": 1}

    def __init__(self, vehicle: Vehicle, after_s: float, volts: float = 10.0):
        self.vehicle, self.after_s, self.volts = vehicle, after_s, volts
        self.fired: float | None = None

    def __call__(self, telemetry: Telemetry) -> None:
        now = telemetry.positions[-1][0]
        pumping = telemetry.pump and telemetry.pump[-1][1] > PUMP_OFF_PWM + 100
        if self.fired is None and pumping and now - self.vehicle.started > self.after_s:
            link = self.vehicle.link
            link.mav.param_set_send(
                link.target_system,
                link.target_component,
                b"SIM_BATT_VOLTAGE",
                self.volts,
                mavlink.MAV_PARAM_TYPE_REAL32,
            )
            self.fired = now


def as_track(recorded: Telemetry, field, start: float):
    """The recorded flight as a :class:`sprayplan.core.track.Track` in ``field``'s frame,
    its clock from ``start`` (s): positions, altitudes, and the pump on where its PWM is
    above its minimum (the PWM last reported before each position)."""
    from sprayplan.core.track import Track

    positions, pump = recorded.arrays()
    keep = positions[:, 0] >= start
    positions = positions[keep]
    xy = field.to_local(positions[:, 1:3])
    index = np.clip(np.searchsorted(pump[:, 0], positions[:, 0], side="right") - 1, 0, len(pump) - 1)
    pumping = pump[index, 1] > PUMP_OFF_PWM
    return Track(positions[:, 0] - start, xy, positions[:, 3], pumping)


def fly_mission(
    vehicle: Vehicle, mission: Path, params: dict | None = None, timeout: float = 900.0, on_sample=None
):
    """Wait for a position, upload ``mission`` with ``sprayplan upload``, set ``params``,
    fly it in AUTO and record it; returns the recorded :class:`Telemetry`, the upload's output
    and the mission's start time (s)."""
    vehicle.wait_ready()
    result = upload(vehicle, mission)
    if result.returncode != 0:
        raise RuntimeError(f"upload failed: {result.stderr.strip() or result.stdout[-300:]}")
    if params:
        vehicle.set_params(params)
    vehicle.arm_and_start()
    return vehicle.record(timeout=timeout, on_sample=on_sample), result.stdout, vehicle.started


def upload(
    vehicle: Vehicle, path: Path, *extra: str, address: str | None = None
) -> subprocess.CompletedProcess:
    """``sprayplan upload PATH --connect ADDRESS`` (default the vehicle's SERIAL1), as a user
    runs it."""
    return vehicle.run(
        [
            sys.executable,
            "-m",
            "sprayplan",
            "upload",
            str(path),
            "--connect",
            address or vehicle.upload_address,
            *extra,
        ]
    )


class LossyProxy:
    """A TCP proxy on loopback between a ground station and a vehicle that drops whole
    MAVLink frames at random (``drop`` of them, in each direction, seeded)."""

    def __init__(self, target_port: int, drop: float, seed: int = 0):
        import random
        import threading

        self.target_port = target_port
        self.drop = drop
        self.random = random.Random(seed)
        self.dropped = {"up": 0, "down": 0}
        self.passed = {"up": 0, "down": 0}
        self.server = socket.socket()
        self.server.bind(("127.0.0.1", 0))
        self.server.listen(1)
        self.port = self.server.getsockname()[1]
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._serve, daemon=True)
        self._thread.start()

    def _frames(self, buffer: bytearray):
        """Complete MAVLink 1 and 2 frames at the buffer's start (what does not parse is
        passed through byte by byte)."""
        while buffer:
            magic = buffer[0]
            if magic == 0xFD and len(buffer) >= 3:
                size = 12 + buffer[1] + (13 if buffer[2] & 1 else 0)
            elif magic == 0xFE and len(buffer) >= 2:
                size = 8 + buffer[1]
            elif magic in (0xFD, 0xFE):
                return
            else:
                size = 1
            if len(buffer) < size:
                return
            frame = bytes(buffer[:size])
            del buffer[:size]
            yield frame

    def _pump(self, source, sink, direction: str) -> None:
        buffer = bytearray()
        source.settimeout(0.2)
        while not self._stop.is_set():
            try:
                data = source.recv(65536)
            except TimeoutError:
                continue
            except OSError:
                return
            if not data:
                return
            buffer.extend(data)
            for frame in self._frames(buffer):
                if len(frame) > 1 and self.random.random() < self.drop:
                    self.dropped[direction] += 1
                    continue
                self.passed[direction] += 1
                try:
                    sink.sendall(frame)
                except OSError:
                    return

    def _serve(self) -> None:
        import threading

        self.server.settimeout(0.2)
        while not self._stop.is_set():
            try:
                client, _ = self.server.accept()
            except TimeoutError:
                continue
            except OSError:
                return
            vehicle = socket.create_connection(("127.0.0.1", self.target_port))
            threads = [
                threading.Thread(target=self._pump, args=(client, vehicle, "up"), daemon=True),
                threading.Thread(target=self._pump, args=(vehicle, client, "down"), daemon=True),
            ]
            for thread in threads:
                thread.start()
            for thread in threads:
                thread.join()
            client.close()
            vehicle.close()

    def close(self) -> None:
        self._stop.set()
        self.server.close()
        self._thread.join(2)


def download(vehicle: Vehicle, mission_type: int) -> list:
    """The vehicle's items of ``mission_type`` as ``MISSION_ITEM_INT`` messages, fetched over
    the monitor link with pymavlink alone (not with the code under test)."""
    link = vehicle.link
    target = (link.target_system, link.target_component)
    for _ in range(10):
        link.mav.mission_request_list_send(*target, mission_type)
        count = link.recv_match(type="MISSION_COUNT", blocking=True, timeout=1.0)
        if count is not None and count.mission_type == mission_type:
            break
    else:
        raise RuntimeError("no MISSION_COUNT")
    items = []
    for seq in range(count.count):
        for _ in range(10):
            link.mav.mission_request_int_send(*target, seq, mission_type)
            item = link.recv_match(type="MISSION_ITEM_INT", blocking=True, timeout=1.0)
            if item is not None and item.seq == seq and item.mission_type == mission_type:
                items.append(item)
                break
        else:
            raise RuntimeError(f"item {seq} never came")
    link.mav.mission_ack_send(*target, mavlink.MAV_MISSION_ACCEPTED, mission_type)
    return items
