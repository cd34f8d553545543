"""``sprayplan serve`` for the tests, started as a user starts it: in its own process, on a
free port, its printed address read back."""

from __future__ import annotations

import re
import subprocess
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

import pytest


@dataclass
class Served:
    address: str  # as printed, with its ?token= where it has one
    stderr: str = ""  # what the server wrote, once it has stopped


@contextmanager
def serving(*options: str) -> Iterator[Served]:
    """``sprayplan serve --port 0 OPTIONS`` until the block ends (then its ``stderr``)."""
    process = subprocess.Popen(
        [sys.executable, "-m", "sprayplan", "serve", "--port", "0", *options],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    line = process.stdout.readline()
    match = re.search(r"http://\S+", line)
    if match is None:
        process.kill()
        pytest.fail(f"sprayplan serve did not start: {line}{process.stderr.read()}")
    served = Served(match.group(0))
    try:
        yield served
    finally:
        process.terminate()
        served.stderr = process.communicate(timeout=30)[1]
