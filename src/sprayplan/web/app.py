"""The map page's server: its page and assets, and a JSON API that plans with the same code
and the same messages as the command line.

| request | body | answer |
|---|---|---|
| ``GET /`` | | the page |
| ``GET /api/config`` | | tile URL, methods, formats, body limit |
| ``POST /api/read?name=FILE[&layer=L&crs=C]`` | a field file's bytes | its fields in degrees |
| ``POST /api/fit[?altitude=H]`` | a drops CSV's bytes | the fitted paraboloid |
| ``POST /api/plan`` | a plan request (JSON) | map layers, figures, sorties, parameters |
| ``POST /api/export/FORMAT`` | a plan request | the mission file (a ``.zip`` for several) |
| ``POST /api/upload`` | a plan request with ``connect`` | progress lines (NDJSON) |

A plan request is ``{"field": {"name", "fields": [ring, ...], "holes": [...],
"no_spray": [...]}, "start": [lat, lon], "refill": [lat, lon], "settings": {...}}`` with
rings of ``[lat, lon]`` degrees (``"flown": false`` leaves out the ArduCopter model's
flight, for answers while a vertex is dragged); ``settings`` are the long options of ``sprayplan plan``
without their dashes (``{"radius": 2.5, "method": "spray", "allow-hover": true}``), read
by the ``read_settings`` the command line gives (so an unknown setting is refused and a bad
value gets the command line's message).

A server listening beyond this computer is given a token, which every ``/api/`` request must
carry (403 otherwise). An error answers ``{"error": message, "where": part}`` where ``part`` names what caused
it (``file``, ``field``, ``settings``, ``start``, ``refill``, ``upload``, ``request``), with
status 400 (413 for a body over the limit); no traceback leaves the server. Requests that
act (every ``POST``) must say their content type (``application/json`` or
``application/octet-stream``), which a page of another site cannot send without the
browser asking first, and the ``Host`` must be one the server listens as (no DNS
rebinding). Nothing a request contains becomes a path on disk: files are read from a fresh
temporary folder under a fixed name.
"""

from __future__ import annotations

import asyncio
import io
import json
import logging
import re
import secrets
import tempfile
import zipfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from importlib.metadata import version
from pathlib import Path

import numpy as np
from starlette.applications import Starlette
from starlette.concurrency import run_in_threadpool
from starlette.middleware import Middleware
from starlette.middleware.trustedhost import TrustedHostMiddleware
from starlette.requests import Request
from starlette.responses import FileResponse, JSONResponse, Response, StreamingResponse
from starlette.routing import Mount, Route
from starlette.staticfiles import StaticFiles

from ..api import plan as plan_field
from ..core.field import Field
from ..core.plan import Plan
from ..errors import InputError, SprayplanError
from ..evaluate import evaluate
from ..evaluate.flown import figures_and_report
from ..geometry.geodesy import check_latlon
from ..io.shape import FieldShape, checked_latlon, field_from_shape, number_pair, short
from ..planners import available
from ..vehicle.mavlink import mavlink
from ..vehicle.mission import MissionOptions
from . import layers

STATIC = Path(__file__).parent / "static"
MAX_BODY_BYTES = 32 * 1024 * 1024
DEFAULT_TILES = "https://tile.openstreetmap.org/{z}/{x}/{y}.png"
DRAWN = "the drawn field"
EXPORTS = {
    "waypoints": ".waypoints",
    "plan": ".plan",
    "fence": ".fence",
    "fen": ".fen",
    "kml": ".kml",
    "geojson": ".geojson",
    "png": ".png",
}
MEDIA = {".png": "image/png", ".zip": "application/zip", ".geojson": "application/geo+json"}
CONNECTION = re.compile(
    r"^(udp|udpin|udpout|udpbcast|tcp|tcpin):[\w.\-]+:\d{1,5}$|^/dev/[\w.\-/]+$|^COM\d{1,3}$"
)
"""Connection strings to a vehicle: a network address, a serial device or port (never a
file, which pymavlink would otherwise read or write)."""

KINDS = {
    mavlink.MAV_MISSION_TYPE_MISSION: "mission items",
    mavlink.MAV_MISSION_TYPE_FENCE: "fence items",
    mavlink.MAV_MISSION_TYPE_RALLY: "rally points",
}
log = logging.getLogger("sprayplan.web")


@dataclass(frozen=True)
class PlanSettings:
    """What the settings of a plan request say: :func:`sprayplan.plan`'s keywords (the
    points aside), how the mission is written, and the autopilot's ``SPRAY_SPEED_MIN`` (m/s)."""

    keywords: dict
    options: MissionOptions
    spray_speed_min: float


SettingsReader = Callable[[dict], PlanSettings]


class RequestError(Exception):
    """A request the server refuses: its message, what part of the request caused it, and
    the HTTP status."""

    def __init__(self, message: str, where: str, status: int = 400) -> None:
        super().__init__(message)
        self.where = where
        self.status = status


@contextmanager
def blame(where: str) -> Iterator[None]:
    """Errors a user can fix, raised inside, as a refusal naming ``where``."""
    try:
        yield
    except SprayplanError as exc:
        raise RequestError(str(exc), where) from None
    except OSError as exc:
        raise RequestError(f"{exc.strerror or exc}", where) from None


# --- requests ----------------------------------------------------------------------------


async def _body(request: Request, kinds: tuple[str, ...]) -> bytes:
    kind = request.headers.get("content-type", "").split(";")[0].strip().lower()
    if kind not in kinds:
        raise RequestError(
            f"send the request as {' or '.join(kinds)}, not {kind or 'no type'}", "request", 415
        )
    limit = request.app.state.max_body
    too_big = RequestError(
        f"the request is larger than the server's limit of {limit / 2**20:g} MB; start the server "
        "with a larger --max-body, or split the file",
        "file" if kind == "application/octet-stream" else "request",
        413,
    )
    declared = request.headers.get("content-length", "")
    if declared.isdigit() and int(declared) > limit:
        raise too_big
    chunks, size = [], 0
    async for chunk in request.stream():
        size += len(chunk)
        if size > limit:
            raise too_big
        chunks.append(chunk)
    return b"".join(chunks)


async def _json(request: Request) -> dict:
    raw = await _body(request, ("application/json",))
    try:
        document = json.loads(raw)
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise RequestError(f"the request is not valid JSON ({exc})", "request") from None
    if not isinstance(document, dict):
        raise RequestError(f"the request must be a JSON object, got {short(document)}", "request")
    return document


def _ring(value: object, what: str) -> np.ndarray:
    if not isinstance(value, list) or len(value) < 3:
        raise RequestError(f"{DRAWN}: {what} needs at least 3 vertices, got {short(value)}", "field")
    rows = []
    with blame("field"):
        for k, position in enumerate(value):
            where = f"{DRAWN}: {what}, vertex {k + 1}"
            rows.append(checked_latlon(*number_pair(position, where, "lat, lon"), where))
    return np.array(rows)


def _rings(document: dict, key: str, what: str) -> list[np.ndarray]:
    value = document.get(key) or []
    if not isinstance(value, list):
        raise RequestError(f"{DRAWN}: {key!r} must be a list of polygons, got {short(value)}", "field")
    return [_ring(ring, f"{what} {k + 1}") for k, ring in enumerate(value)]


def read_drawn_field(document: object) -> Field:
    """The field of a plan request: ``fields`` (the first the outline, others further
    parts), ``holes`` (obstacles) and ``no_spray`` zones as rings of ``[lat, lon]``."""
    if not isinstance(document, dict):
        raise RequestError("draw the field first: the request has no field", "field")
    unknown = sorted(set(document) - {"name", "fields", "holes", "no_spray"})
    if unknown:
        raise RequestError(f"unknown field keys {', '.join(map(repr, unknown))}", "field")
    outlines = _rings(document, "fields", "field polygon")
    if not outlines:
        raise RequestError("draw the field first: it has no polygon", "field")
    shape = FieldShape(
        outlines[0],
        tuple(_rings(document, "holes", "obstacle")),
        str(document.get("name") or "field")[:80],
        DRAWN,
        no_spray=tuple(_rings(document, "no_spray", "no-spray zone")),
        parts=tuple(outlines[1:]),
    )
    with blame("field"):
        return field_from_shape(shape)


def _point(field: Field, value: object, where: str) -> np.ndarray | None:
    if value is None:
        return None
    with blame(where):
        lat, lon = number_pair(value, f"the {where} point", "lat, lon")
        check_latlon(lat, lon)
    return field.to_local(np.array([[lat, lon]]))[0]


@dataclass(frozen=True)
class Planned:
    plan: Plan
    settings: PlanSettings


def _plan(request_body: dict, read_settings: SettingsReader) -> Planned:
    unknown = sorted(
        set(request_body) - {"field", "start", "refill", "settings", "connect", "flight", "flown"}
    )
    if unknown:
        raise RequestError(f"unknown request keys {', '.join(map(repr, unknown))}", "request")
    field = read_drawn_field(request_body.get("field"))
    settings_document = request_body.get("settings") or {}
    if not isinstance(settings_document, dict):
        raise RequestError(f"settings must be an object, got {short(settings_document)}", "settings")
    with blame("settings"):
        settings = read_settings(settings_document)
    start = _point(field, request_body.get("start"), "start")
    refill = _point(field, request_body.get("refill"), "refill")
    try:
        result = plan_field(field, start=start, end=start, refill=refill, **settings.keywords)
    except InputError as exc:
        raise RequestError(str(exc), "settings") from None
    except SprayplanError as exc:
        raise RequestError(str(exc), "field") from None
    return Planned(result, settings)


def _answer(planned: Planned, flown: bool = True) -> dict:
    """The page's answer; without ``flown`` (while a vertex is dragged) the ArduCopter
    model's flight, nine tenths of the time, and the dose are left for the answer when the
    drag ends."""
    result, settings = planned.plan, planned.settings
    if flown:
        figures, report = figures_and_report(result, settings.options, settings.spray_speed_min)
    else:
        figures, report = evaluate(result), None
    return {
        "name": result.field.name,
        "method": result.method,
        "radius_m": result.radius,
        "altitude_m": result.altitude,
        "notes": list(result.notes),
        "layers": layers.plan_layers(result),
        "figures": layers.figures_table(figures, report, result),
        "sorties": layers.sortie_rows(result),
        "parameters": layers.autopilot_parameters(result, report, settings.options.firmware),
    }


# --- endpoints ---------------------------------------------------------------------------


async def page(request: Request) -> Response:
    return FileResponse(STATIC / "index.html", media_type="text/html")


async def config(request: Request) -> Response:
    return JSONResponse(
        {
            "version": version("sprayplan"),
            "tiles": request.app.state.tiles,
            "methods": available(),
            "formats": list(EXPORTS),
            "max_body_bytes": request.app.state.max_body,
        }
    )


def _suffix(name: str, known: tuple[str, ...] | set[str], what: str) -> str:
    suffix = Path(name).suffix.lower()
    if suffix not in known:
        raise RequestError(
            f"{name}: unknown {what} type {suffix!r}; use one of {', '.join(sorted(known))}", "file"
        )
    return suffix


@contextmanager
def received(name: str, data: bytes, filename: str) -> Iterator[Path]:
    """A file the page sent (``name`` as the user's, ``data`` its bytes) at ``filename`` in
    a fresh temporary folder, removed after; a reader's refusal inside names the file as the
    user knows it."""
    with tempfile.TemporaryDirectory(prefix="sprayplan-") as folder:
        path = Path(folder) / filename
        path.write_bytes(data)
        try:
            yield path
        except SprayplanError as exc:
            raise RequestError(str(exc).replace(str(path), name), "file") from None


def _read_fields(name: str, data: bytes, layer: str | None, crs: str | None) -> list[dict]:
    from ..io import READERS, read_field_shape
    from ..io.farm import FARM_ONLY_SUFFIXES, GIS_SUFFIXES, complete_shape, read_farm

    suffix = _suffix(name, {*READERS, *FARM_ONLY_SUFFIXES}, "field file")
    with received(name, data, f"upload{suffix}") as path:
        if suffix in FARM_ONLY_SUFFIXES:
            shapes = [complete_shape(f) for f in read_farm(path, layer=layer, crs=crs)]
        else:  # as sprayplan plan reads it, with its messages; GeoJSON of many fields aside
            try:
                shapes = [read_field_shape(path)]
            except SprayplanError as first:
                if suffix not in GIS_SUFFIXES:
                    raise
                try:
                    shapes = [complete_shape(f) for f in read_farm(path, layer=layer, crs=crs)]
                except SprayplanError:
                    raise first from None
    fields = []
    for shape in shapes:
        rings = [shape.exterior, *shape.parts]
        fields.append(
            {
                "name": shape.name,
                "fields": [r.tolist() for r in rings],
                "holes": [r.tolist() for r in shape.holes],
                "no_spray": [r.tolist() for r in shape.no_spray],
            }
        )
    if not fields:
        raise RequestError(f"{name}: holds no field polygon", "file")
    return fields


async def read(request: Request) -> Response:
    data = await _body(request, ("application/octet-stream",))
    name = request.query_params.get("name", "")
    layer = request.query_params.get("layer") or None
    crs = request.query_params.get("crs") or None
    fields = await run_in_threadpool(_read_fields, name, data, layer, crs)
    return JSONResponse({"fields": fields})


def _fit(name: str, data: bytes, altitude: float | None) -> dict:
    from ..core.sprinkler import fit_paraboloid
    from ..io.drops import read_drops

    _suffix(name, (".csv",), "drops file")
    with received(name, data, "drops.csv") as path:
        fit = fit_paraboloid(read_drops(path), altitude=altitude)
    return {
        "a": fit.a,
        "b": fit.b,
        "altitude_m": fit.altitude,
        "radius_m": fit.radius,
        "rms_m": fit.rms,
        "drops": fit.n_points,
    }


async def fit(request: Request) -> Response:
    data = await _body(request, ("application/octet-stream",))
    text = request.query_params.get("altitude") or None
    try:
        altitude = None if text is None else float(text)
    except ValueError:
        raise RequestError(f"altitude must be a number of metres, got {text!r}", "settings") from None
    answer = await run_in_threadpool(_fit, request.query_params.get("name", ""), data, altitude)
    return JSONResponse(answer)


async def plan(request: Request) -> Response:
    document = await _json(request)
    reader = request.app.state.read_settings
    flown = document.get("flown", True)
    if not isinstance(flown, bool):
        raise RequestError(f"flown is true or false, got {short(flown)}", "request")
    async with request.app.state.planning:  # one at a time: a dragged vertex sends many
        if await request.is_disconnected():  # the page gave up on it for a newer one
            return Response(status_code=499)
        answer = await run_in_threadpool(lambda: _answer(_plan(document, reader), flown))
    return JSONResponse(answer)


def _export(document: dict, reader: SettingsReader, kind: str) -> tuple[bytes, str]:
    from ..batch.run import folder_name
    from ..io.export import write_outputs

    planned = _plan(document, reader)
    result = planned.plan
    stem = folder_name(result.field.name)
    with tempfile.TemporaryDirectory(prefix="sprayplan-") as folder:
        target = Path(folder) / f"{stem}{EXPORTS[kind]}"
        with blame("field"):
            if kind == "png":
                from ..plots.plans import save_result_png

                written = [save_result_png(result, target)]
            else:
                written = write_outputs(result, [target], planned.settings.options, evaluate(result))
        if len(written) == 1:
            return written[0].read_bytes(), written[0].name
        archive = io.BytesIO()
        with zipfile.ZipFile(archive, "w", zipfile.ZIP_DEFLATED) as bundle:
            for path in written:
                bundle.write(path, path.name)
        return archive.getvalue(), f"{stem}-{kind}.zip"


async def export(request: Request) -> Response:
    kind = request.path_params["kind"]
    if kind not in EXPORTS:
        raise RequestError(f"unknown format {kind!r}; use one of {', '.join(EXPORTS)}", "request", 404)
    document = await _json(request)
    data, filename = await run_in_threadpool(_export, document, request.app.state.read_settings, kind)
    media = MEDIA.get(Path(filename).suffix, "application/octet-stream")
    return Response(
        data, media_type=media, headers={"Content-Disposition": f'attachment; filename="{filename}"'}
    )


def _missions(document: dict, reader: SettingsReader) -> list[tuple[int, list]]:
    """What goes up for the chosen flight, read back from its ``.plan`` as ``sprayplan
    upload`` reads a file: mission, fence and rally point."""
    from ..io.export import export as export_file
    from ..io.export import flights
    from ..io.mission_files import read_upload

    planned = _plan(document, reader)
    every = flights(planned.plan)
    number = document.get("flight", 1)
    if not isinstance(number, int) or not 1 <= number <= len(every):
        raise RequestError(f"flight must be a number from 1 to {len(every)}, got {short(number)}", "upload")
    with tempfile.TemporaryDirectory(prefix="sprayplan-") as folder, blame("field"):
        path = export_file(every[number - 1], Path(folder) / "mission.plan", planned.settings.options)
        return read_upload(path)


async def upload(request: Request) -> Response:
    document = await _json(request)
    address = document.get("connect")
    if not isinstance(address, str) or not CONNECTION.match(address.strip()):
        raise RequestError(
            f"connect to a vehicle by tcp:HOST:PORT, udpin:0.0.0.0:PORT, udpout:HOST:PORT or a serial "
            f"device (/dev/ttyUSB0, COM3), got {short(address)}",
            "upload",
        )
    missions = await run_in_threadpool(_missions, document, request.app.state.read_settings)
    loop = asyncio.get_running_loop()
    lines: asyncio.Queue = asyncio.Queue()

    def say(item: dict) -> None:
        loop.call_soon_threadsafe(lines.put_nowait, item)

    def send() -> None:
        from ..vehicle.upload import Link
        from ..vehicle.upload import upload as upload_missions

        try:
            upload_missions(address.strip(), missions, Link(), progress=lambda line: say({"progress": line}))
            counts = ", ".join(f"{len(items)} {KINDS.get(kind, 'items')}" for kind, items in missions)
            say({"done": f"uploaded and read back: {counts}"})
        except SprayplanError as exc:
            say({"error": str(exc), "where": "upload"})
        except Exception:  # the answer is a stream already under way: it must end with words
            log.exception("upload to %s failed", address)
            say({"error": "the upload failed inside the server (logged there)", "where": "upload"})

    async def stream():
        task = loop.run_in_executor(None, send)
        while True:
            item = await lines.get()
            yield json.dumps(item) + "\n"
            if "progress" not in item:
                break
        await task

    return StreamingResponse(stream(), media_type="application/x-ndjson")


# --- the app -----------------------------------------------------------------------------


async def refused(request: Request, exc: Exception) -> Response:
    assert isinstance(exc, RequestError)
    return JSONResponse({"error": str(exc), "where": exc.where}, status_code=exc.status)


async def failed(request: Request, exc: Exception) -> Response:
    log.exception("%s %s failed", request.method, request.url.path, exc_info=exc)
    return JSONResponse(
        {
            "error": f"sprayplan failed inside the server ({type(exc).__name__}); it is logged there",
            "where": "request",
        },
        status_code=500,
    )


async def secured(request: Request, call_next):
    token = request.app.state.token
    if token and request.url.path.startswith("/api/"):
        given = request.headers.get("x-sprayplan-token", "")
        if not secrets.compare_digest(given.encode(), token.encode()):
            return JSONResponse(
                {
                    "error": "this server asks for the token it printed when it started: open the page "
                    "at the address it printed (…/?token=...)",
                    "where": "request",
                },
                status_code=403,
            )
    response = await call_next(request)
    response.headers["X-Content-Type-Options"] = "nosniff"
    response.headers["Content-Security-Policy"] = (
        "default-src 'self'; img-src * data: blob:; style-src 'self' 'unsafe-inline'; frame-ancestors 'none'"
    )
    return response


def create_app(
    read_settings: SettingsReader,
    tiles: str = DEFAULT_TILES,
    hosts: tuple[str, ...] = ("127.0.0.1", "localhost"),
    max_body: int = MAX_BODY_BYTES,
    token: str | None = None,
) -> Starlette:
    """The page's server: settings read by ``read_settings``, base tiles from ``tiles``
    (``{z}/{x}/{y}`` URL; empty for the grid alone), answering only as ``hosts``, request
    bodies up to ``max_body`` bytes; with a ``token``, API requests must carry it (header
    ``X-Sprayplan-Token``; the page takes it from its address's ``?token=``)."""
    from starlette.middleware.base import BaseHTTPMiddleware

    app = Starlette(
        routes=[
            Route("/", page),
            Route("/api/config", config),
            Route("/api/read", read, methods=["POST"]),
            Route("/api/fit", fit, methods=["POST"]),
            Route("/api/plan", plan, methods=["POST"]),
            Route("/api/export/{kind}", export, methods=["POST"]),
            Route("/api/upload", upload, methods=["POST"]),
            Mount("/static", StaticFiles(directory=STATIC), name="static"),
        ],
        middleware=[
            Middleware(TrustedHostMiddleware, allowed_hosts=list(hosts)),
            Middleware(BaseHTTPMiddleware, dispatch=secured),
        ],
        exception_handlers={RequestError: refused, Exception: failed},
    )
    app.state.read_settings = read_settings
    app.state.tiles = tiles
    app.state.max_body = max_body
    app.state.token = token
    app.state.planning = asyncio.Lock()
    return app
