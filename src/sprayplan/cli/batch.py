"""``sprayplan batch FIELDS... --out DIR``: plan every field of farm files, each into its
folder, with ``summary.csv`` and ``plans.gpkg``; resumable; serial or on Dask."""

from __future__ import annotations

import argparse
import copy
import os
import sys
from dataclasses import replace
from pathlib import Path

from ..errors import InputError, SprayplanError
from ..planners import available
from .common import add_cluster_options, add_farm_options, mission_options
from .plan import add_pattern_option, add_plan_options, plan_keywords

ATTRIBUTE_OPTIONS = {
    "radius": float,
    "altitude": float,
    "speed": float,
    "margin": float,
    "tank": float,
    "battery": float,
    "reserve": float,
    "rate": float,
    "flow": float,
    "method": str,
}
"""Settings a field's attribute may give (``--attribute radius=SWATH_R``)."""


def _formats(text: str) -> tuple[str, ...]:
    from ..batch import FORMAT_FILES

    names = tuple(dict.fromkeys(n.strip().lower().lstrip(".") for n in text.split(",") if n.strip()))
    unknown = [n for n in names if n not in FORMAT_FILES]
    if not names or unknown:
        raise argparse.ArgumentTypeError(
            f"unknown format(s) {', '.join(unknown) if unknown else repr(text)}; "
            f"use some of {', '.join(FORMAT_FILES)}"
        )
    return names


def _attributes(text: str) -> dict[str, str]:
    pairs = {}
    for item in filter(None, (i.strip() for i in text.split(","))):
        option, sep, column = item.partition("=")
        option = option.strip().replace("-", "_")
        if not sep or not column.strip() or option not in ATTRIBUTE_OPTIONS:
            raise argparse.ArgumentTypeError(
                f"--attribute {item!r}: expected OPTION=ATTRIBUTE with OPTION one of "
                + ", ".join(ATTRIBUTE_OPTIONS)
            )
        pairs[option] = column.strip()
    return pairs


def add_parser(commands) -> None:
    from ..batch import DEFAULT_FORMATS, FORMAT_FILES

    p = commands.add_parser(
        "batch",
        help="plan every field of farm files (Shapefile, GeoPackage, ISOXML, ...) into a folder each",
    )
    p.add_argument(
        "fields",
        nargs="+",
        metavar="FIELDS",
        help="files of fields: .shp, .zip (a zipped Shapefile), .gpkg, .fgb, .geojson, ISOXML .xml, "
        "or any single-field file",
    )
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (made if missing)")
    add_farm_options(p)
    p.add_argument(
        "--name-field",
        metavar="ATTRIBUTE",
        help="the attribute naming each field (default: the first of name, field_name, ... present)",
    )
    p.add_argument(
        "--attribute",
        type=_attributes,
        default={},
        metavar="OPTION=ATTRIBUTE",
        help="take a setting from each field's attribute where it has one, e.g. radius=SWATH_R "
        f"(comma-separated; options: {', '.join(ATTRIBUTE_OPTIONS)})",
    )
    p.add_argument(
        "--formats",
        type=_formats,
        default=DEFAULT_FORMATS,
        metavar="LIST",
        help=f"files for each field (default {','.join(DEFAULT_FORMATS)}; of {','.join(FORMAT_FILES)})",
    )
    add_cluster_options(p, default_workers=os.cpu_count() or 1)
    add_plan_options(p)
    add_pattern_option(p)
    p.set_defaults(run=run)


def _setting(farm, option: str, column: str, args: argparse.Namespace):
    if column not in farm.attributes:
        present = ", ".join(farm.attributes) or "none"
        raise InputError(
            f"no attribute {column!r} for --attribute {option}={column}; its attributes: {present}"
        )
    value = farm.attributes[column]
    if value is None or value == "":
        return getattr(args, option)  # no value in this field: the command's
    if ATTRIBUTE_OPTIONS[option] is str:
        value = str(value)
        if option == "method" and value not in available():
            raise InputError(
                f"attribute {column} = {value!r} is not a method; use one of {', '.join(available())}"
            )
        return value
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InputError(f"attribute {column} = {value!r} is not a number for {option}") from None
    return number


def _settings(farm, args: argparse.Namespace) -> tuple[dict, object]:
    own = copy.copy(args)
    for option, column in args.attribute.items():
        setattr(own, option, _setting(farm, option, column, args))
    return plan_keywords(own), mission_options(own)


def build_jobs(args: argparse.Namespace) -> list:
    """One job per field of every file; a file or field that fails to read, or whose
    attributes give bad settings, becomes a job that fails with its message."""
    from ..batch.job import FieldJob
    from ..batch.run import unique_folders
    from ..io.farm import read_farm, to_field

    reach = max(args.buffer.values(), default=0.0)
    several = len(args.fields) > 1
    names = [Path(name).name for name in args.fields]
    distinct = len(set(names)) == len(names)
    jobs = []
    for name in args.fields:
        path = Path(name)
        label = path.name if distinct else str(path)
        try:
            farms = read_farm(path, args.layer, args.crs, args.name_field, reach)
            if not farms:
                raise InputError(f"{path}: holds no field polygon")
        except SprayplanError as exc:
            jobs.append(FieldJob(label, path.stem, "", str(path), None, formats=args.formats, error=str(exc)))
            continue
        for farm in farms:
            key = f"{label}:{farm.key}" if several else farm.key
            job = FieldJob(key, farm.name, "", farm.shape.source, None, formats=args.formats)
            try:
                field = to_field(farm, args.buffer)
                job = replace(job, field=field)
                keywords, options = _settings(farm, args)
                job = replace(job, keywords=keywords, options=options)
            except SprayplanError as exc:
                job = replace(job, error=str(exc))
            jobs.append(job)
    folders = unique_folders([job.name or job.key for job in jobs])
    return [replace(job, folder=folder) for job, folder in zip(jobs, folders, strict=True)]


def run(args: argparse.Namespace) -> int:
    from ..batch.run import SUMMARY_CSV, SUMMARY_GPKG, run_batch

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out}: is a file, not a folder")
    if not args.attribute:
        plan_keywords(args)  # settings the same for every field fail once, before any reading
    jobs = build_jobs(args)
    outcomes, skipped = run_batch(jobs, out, args.workers, args.scheduler)
    failures = [o.row for o in outcomes if o.row["status"] != "ok"]
    for row in failures[:20]:
        print(f"failed: {row['id']} {row['name']!r}: {row['error']}", file=sys.stderr)
    if len(failures) > 20:
        print(f"... and {len(failures) - 20} more failures (summary.csv lists them all)", file=sys.stderr)
    print(
        f"{len(outcomes) - len(failures)} of {len(outcomes)} fields planned, {len(failures)} failed, "
        f"{skipped} already done; wrote {out / SUMMARY_CSV}, {out / SUMMARY_GPKG} and a folder per field"
    )
    return 1 if failures else 0
