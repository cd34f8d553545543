"""A batch of fields into a folder: ``DIR/<field>/`` with each field's missions and picture,
``DIR/summary.csv`` and ``DIR/plans.gpkg`` (layers ``fields`` and ``paths``, one row per
field, the summary's columns as attributes).

Each field's folder ends with ``result.json``, written last and atomically, carrying the
job's fingerprint (field, settings, version): a second run with the same fingerprint takes
the field from it instead of planning again, so a batch stopped by Ctrl-C resumes where it
stopped. Fields that failed are tried again.
"""

from __future__ import annotations

import csv
import io
import json
import re
from collections.abc import Sequence
from pathlib import Path

import shapely
from tqdm import tqdm

from ..io.atomic import atomic_path, write_text
from . import FORMAT_FILES
from .job import COLUMNS, FieldJob, FieldOutcome, plan_job
from .tasks import run_tasks

RESULT_FILE = "result.json"
SUMMARY_CSV = "summary.csv"
SUMMARY_GPKG = "plans.gpkg"
OWNED_SUFFIXES = {Path(name).suffix for name in FORMAT_FILES.values()}


def folder_name(text: str) -> str:
    """A safe folder name from a field's name: letters (any script), digits, ``-``, ``_`` and
    ``.`` only, no leading dot, at most 60 characters (a name from a file never becomes a
    path)."""
    name = re.sub(r"[^\w.-]+", "_", text).strip("._")[:60].strip("._")
    return name or "field"


def unique_folders(labels: Sequence[str]) -> list[str]:
    """:func:`folder_name` of each label, numbered where two would be the same folder
    (case aside, for case-insensitive disks)."""
    used: set[str] = set()
    result = []
    for label in labels:
        name = base = folder_name(label)
        count = 1
        while name.lower() in used:
            count += 1
            name = f"{base}-{count}"
        used.add(name.lower())
        result.append(name)
    return result


def _encode(outcome: FieldOutcome, fingerprint: str) -> str:
    return json.dumps(
        {
            "fingerprint": fingerprint,
            "row": outcome.row,
            "files": sorted(outcome.files),
            "field_wkb": None if outcome.field_wkb is None else outcome.field_wkb.hex(),
            "path_wkb": None if outcome.path_wkb is None else outcome.path_wkb.hex(),
        },
        indent=1,
    )


def _kept(folder: Path, fingerprint: str, only_ok: bool = True) -> FieldOutcome | None:
    """The outcome kept in ``folder`` for this fingerprint: one that planned with every file
    still there, or with ``only_ok=False`` one that failed too."""
    try:
        kept = json.loads((folder / RESULT_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if kept.get("fingerprint") != fingerprint:
        return None
    if only_ok and kept.get("row", {}).get("status") != "ok":
        return None
    if only_ok and not all((folder / name).is_file() for name in kept.get("files", [])):
        return None
    hexes = [kept.get("field_wkb"), kept.get("path_wkb")]
    field_wkb, path_wkb = (None if h is None else bytes.fromhex(h) for h in hexes)
    return FieldOutcome(kept["row"], {}, field_wkb, path_wkb)


def _store(folder: Path, outcome: FieldOutcome, fingerprint: str) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    for old in folder.iterdir():  # a previous run's files that this one does not write
        if old.is_file() and old.suffix in OWNED_SUFFIXES and old.name not in outcome.files:
            old.unlink()
    for name, data in outcome.files.items():
        with atomic_path(folder / name) as tmp:
            tmp.write_bytes(data)
    write_text(folder / RESULT_FILE, _encode(outcome, fingerprint) + "\n")


def summary_csv(rows: Sequence[dict]) -> str:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=COLUMNS, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: "" if row.get(k) is None else row[k] for k in COLUMNS})
    return buffer.getvalue()


def write_summary(out: Path, outcomes: Sequence[FieldOutcome]) -> list[Path]:
    """``summary.csv`` and ``plans.gpkg`` of the outcomes, in the batch's order."""
    from ..io.gis import write_layers

    rows = [o.row for o in outcomes]
    written = [write_text(out / SUMMARY_CSV, summary_csv(rows))]
    columns = {c: [row.get(c) for row in rows] for c in COLUMNS}
    layers = [
        ("fields", list(shapely.from_wkb([o.field_wkb for o in outcomes])), columns),
        ("paths", list(shapely.from_wkb([o.path_wkb for o in outcomes])), columns),
    ]
    written.append(write_layers(out / SUMMARY_GPKG, layers))
    return written


def run_batch(
    jobs: Sequence[FieldJob],
    out: Path,
    workers: int = 1,
    scheduler: str | None = None,
    progress: bool | None = None,
) -> tuple[list[FieldOutcome], int]:
    """Plan every job into ``out`` (see the module's docstring), skipping those finished by
    an earlier run with the same fingerprint; the outcomes in the jobs' order and how many
    were skipped. The summary is written even when the run is interrupted."""
    out.mkdir(parents=True, exist_ok=True)
    fingerprints = [job.fingerprint() for job in jobs]
    outcomes: list[FieldOutcome | None] = [
        _kept(out / j.folder, f) for j, f in zip(jobs, fingerprints, strict=True)
    ]
    todo = [k for k, outcome in enumerate(outcomes) if outcome is None]
    skipped = len(jobs) - len(todo)
    bar = tqdm(
        total=len(jobs),
        initial=skipped,
        desc="fields",
        unit="field",
        disable=None if progress is None else not progress,
    )
    counts = {"ok": 0, "failed": 0, "skipped": skipped}
    bar.set_postfix(counts)

    def finished(position: int, outcome: FieldOutcome) -> None:
        k = todo[position]
        _store(out / jobs[k].folder, outcome, fingerprints[k])
        outcomes[k] = outcome
        counts["ok" if outcome.row["status"] == "ok" else "failed"] += 1
        bar.set_postfix(counts, refresh=False)

    try:
        run_tasks(plan_job, [jobs[k] for k in todo], workers, scheduler, bar, finished)
    finally:
        bar.close()
        for k in todo:  # a Ctrl-C between a field's result.json and its outcome: take the file
            if outcomes[k] is None:
                outcomes[k] = _kept(out / jobs[k].folder, fingerprints[k], only_ok=False)
        settled = [o for o in outcomes if o is not None]  # all of them unless interrupted
        write_summary(out, settled)
    return settled, skipped
