"""``sprayplan pattern fit FILE`` and ``sprayplan pattern swath [FILE]``: a sprinkler's
lateral deposit pattern from a pattern test, and its effective swath (ASABE S386.2)."""

from __future__ import annotations

import argparse

from ..core.pattern import ASABE_CV_LIMIT, MODES
from ..errors import InputError
from .common import add_footprint_options


def add_parser(commands) -> None:
    p = commands.add_parser("pattern", help="a sprinkler's deposit pattern and its effective swath")
    actions = p.add_subparsers(dest="action", required=True)
    fit = actions.add_parser("fit", help="fit and smooth a measured pattern (CSV offset_m,deposit)")
    fit.add_argument(
        "file", help="CSV offset_m,deposit: offset from the track (m, left positive), amount caught"
    )
    fit.add_argument("--png", help="draw the samples and the fitted pattern to this PNG")
    fit.add_argument("-o", "--output", help="write the fitted pattern as CSV offset_m,deposit")
    fit.set_defaults(run=run_fit)
    swath = actions.add_parser(
        "swath", help="CV of overlapped passes against spacing; the widest within the limit"
    )
    swath.add_argument(
        "file", nargs="?", help="measured pattern CSV (default: the footprint wetted uniformly)"
    )
    add_footprint_options(swath)
    swath.add_argument(
        "--limit",
        type=float,
        default=ASABE_CV_LIMIT,
        metavar="CV",
        help=f"largest acceptable CV as a fraction (default {ASABE_CV_LIMIT:g}, ASABE S386.2)",
    )
    swath.add_argument("--png", help="draw CV against spacing to this PNG")
    swath.set_defaults(run=run_swath)


def measured(path: str):
    """The pattern fitted to the samples of a pattern test file, and the samples."""
    from ..core.pattern import fit_pattern
    from ..io.pattern import read_pattern_samples

    samples = read_pattern_samples(path)
    try:
        return fit_pattern(*samples), samples
    except InputError as exc:
        raise InputError(f"{path}: {exc}") from None


def run_fit(args: argparse.Namespace) -> int:
    from ..io.atomic import write_text

    pattern, samples = measured(args.file)
    low, high = pattern.wetted
    print(f"samples     {len(samples[0])} at {len(set(samples[0].tolist()))} offsets")
    print(f"wetted      {low:+.2f} to {high:+.2f} m (half-width {pattern.half_width:.2f} m)")
    print(f"centroid    {pattern.centroid:+.3f} m from the track (left positive)")
    print(f"peak        at {pattern.offsets[pattern.deposit.argmax()]:+.2f} m")
    written = []
    if args.output:
        rows = "".join(f"{o:.4f},{d:.6g}\n" for o, d in zip(pattern.offsets, pattern.deposit, strict=True))
        written.append(write_text(args.output, "offset_m,deposit\n" + rows))
    if args.png:
        from ..plots.dose import save_pattern_png

        written.append(save_pattern_png(pattern, args.png, samples))
    if written:
        print("wrote " + ", ".join(map(str, written)))
    return 0


def run_swath(args: argparse.Namespace) -> int:
    from ..core.pattern import effective_swath, under_half_share, uniform_pattern

    if args.file is not None:
        if args.radius is not None or args.paraboloid is not None:
            raise InputError("give a pattern file or a footprint (--radius, --paraboloid), not both")
        pattern, _ = measured(args.file)
        what = f"measured pattern {args.file}"
    else:
        from .common import footprint_keywords

        keywords = footprint_keywords(args)
        if "sprinkler" in keywords:
            ellipse = keywords["sprinkler"].footprint(keywords["altitude"])
            half = max(ellipse.semi_axis_x, ellipse.semi_axis_y)  # held across the lines
        else:
            half = keywords["radius"]
        if not half > 0:
            raise InputError(f"the footprint radius must be positive, got {half!r}")
        pattern = uniform_pattern(half)
        what = f"uniform footprint, {half:.3f} m either side of the track"
    report = effective_swath(pattern, args.limit)
    print(f"pattern     {what}")
    width = 2.0 * pattern.half_width
    print("spacing (m)  " + "  ".join(f"{m:>14}" for m in MODES))
    for share in (0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0):
        k = int(abs(report.spacings - share * width).argmin())
        cells = "  ".join(f"{100.0 * report.cv[m][k]:>13.1f}%" for m in MODES)
        print(f"{report.spacings[k]:>11.2f}  {cells}")
    for mode in MODES:
        widest = report.widest[mode]
        text = (
            "none within the limit"
            if widest is None
            else f"{widest:.3f} m ({widest / width:.3f} of the width)"
        )
        print(f"{mode:<15} widest spacing with CV <= {report.limit:.0%}: {text}")
    written = None
    if args.png:
        from ..plots.dose import save_swath_png

        written = save_swath_png(report, args.png, title=f"CV of overlapped passes: {what}")
    swath = report.effective_swath
    print(f"effective swath {swath:.3f} m")
    below = max(under_half_share(pattern, swath, mode) for mode in MODES)
    print(f"at it, {below:.1%} of the ground under the passes gets less than half the mean deposit")
    if written:
        print(f"wrote {written}")
    return 0
