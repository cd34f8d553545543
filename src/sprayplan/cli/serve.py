"""``sprayplan serve``: the map page on a local web server."""

from __future__ import annotations

import argparse
import ipaddress
import secrets
import socket
import sys

from ..errors import InputError

LOOPBACK = ("127.0.0.1", "localhost", "::1")


def add_parser(commands) -> None:
    s = commands.add_parser("serve", help="the map page: draw a field, see its plan, download or upload it")
    s.add_argument("--port", type=int, default=8765, help="TCP port (default 8765; 0: any free one)")
    s.add_argument(
        "--host",
        default="127.0.0.1",
        help="address to listen on (default 127.0.0.1, this computer only; on another address the "
        "page's requests need the token printed with its address)",
    )
    s.add_argument("--open", action="store_true", help="open the page in the default browser")
    s.add_argument(
        "--tiles",
        default=None,
        metavar="URL",
        help="base map tiles, a {z}/{x}/{y} URL (default OpenStreetMap's; '' for the grid alone, offline)",
    )
    s.add_argument(
        "--max-body", type=float, default=32.0, metavar="MB", help="largest request or file (default 32 MB)"
    )
    s.set_defaults(run=run)


class _Refusing(argparse.ArgumentParser):
    """A parser whose errors are :class:`InputError` (the page shows them), not an exit."""

    def error(self, message: str):
        raise InputError(message)


def settings_parser() -> argparse.ArgumentParser:
    """The options of ``sprayplan plan`` that say how to plan and fly (not the files)."""
    from .plan import add_plan_options

    parser = _Refusing(prog="settings", add_help=False)
    add_plan_options(parser)
    return parser


def settings_reader():
    """``settings -> PlanSettings`` for the page: each key is a long option of ``sprayplan
    plan`` without its dashes, read by the very parser the command line uses."""
    from ..web.app import PlanSettings
    from .common import mission_options
    from .plan import plan_keywords

    parser = settings_parser()
    actions = {a.option_strings[0][2:]: a for a in parser._actions if a.option_strings}

    def read(settings: dict) -> PlanSettings:
        argv = []
        for key, value in settings.items():
            action = actions.get(key)
            if action is None:
                raise InputError(f"unknown setting {key!r}; the settings are {', '.join(sorted(actions))}")
            if action.nargs == 0:  # a flag
                if not isinstance(value, bool):
                    raise InputError(f"--{key} is on or off (true or false), got {value!r}")
                argv += [f"--{key}"] if value else []
            elif value is not None and value != "":
                if isinstance(value, list):
                    value = ",".join(str(v) for v in value)
                argv.append(f"--{key}={value}")
        args = parser.parse_args(argv)
        return PlanSettings(plan_keywords(args), mission_options(args), args.spray_speed_min)

    return read


def _listening(host: str, port: int) -> socket.socket:
    try:
        family = socket.AF_INET6 if ":" in host else socket.AF_INET
        sock = socket.socket(family, socket.SOCK_STREAM)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.bind((host, port))
    except OSError as exc:
        raise InputError(
            f"cannot listen on {host}:{port} ({exc.strerror}); choose another --port, or --port 0 for any"
        ) from None
    sock.listen(64)
    sock.set_inheritable(True)
    return sock


def _hosts(host: str) -> tuple[str, ...]:
    if host in LOOPBACK:
        return LOOPBACK
    try:
        ipaddress.ip_address(host)
    except ValueError:
        return (host,)
    return ("*",) if host in ("0.0.0.0", "::") else (host,)


def run(args: argparse.Namespace) -> int:
    import uvicorn

    from ..web.app import DEFAULT_TILES, create_app

    if not 0 <= args.port <= 65535:
        raise InputError(f"--port must be from 0 to 65535, got {args.port}")
    if args.max_body <= 0:
        raise InputError(f"--max-body must be positive, got {args.max_body:g}")
    tiles = DEFAULT_TILES if args.tiles is None else args.tiles
    if tiles and not tiles.startswith(("http://", "https://")):
        raise InputError(f"--tiles must be an http(s) URL with {{z}}/{{x}}/{{y}}, got {tiles!r}")
    sock = _listening(args.host, args.port)
    port = sock.getsockname()[1]
    shown = f"[{args.host}]" if ":" in args.host else args.host
    address = f"http://{'127.0.0.1' if args.host in ('0.0.0.0', '::') else shown}:{port}/"
    token = None
    if args.host not in LOOPBACK:
        token = secrets.token_urlsafe(16)
        address += f"?token={token}"
        print(
            f"WARNING: listening on {args.host}, not this computer alone: anyone who reaches this "
            "address and learns its token can plan and upload missions to vehicles this computer "
            "can reach (the connection is not encrypted)",
            file=sys.stderr,
        )
    app = create_app(settings_reader(), tiles, _hosts(args.host), int(args.max_body * 2**20), token)
    print(f"sprayplan serve: the map page is at {address} (Ctrl-C stops it)", flush=True)
    if args.open:
        import threading
        import webbrowser

        threading.Timer(0.5, webbrowser.open, [address]).start()
    server = uvicorn.Server(uvicorn.Config(app, log_level="warning", access_log=False))
    server.run(sockets=[sock])
    return 0
