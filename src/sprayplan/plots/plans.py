"""Pictures of plans (matplotlib figures without pyplot, so no GUI backend is touched;
axes in local ENU metres)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import shapely
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import Ellipse, PathPatch
from matplotlib.path import Path as MplPath
from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar

from ..core.plan import Plan
from ..geometry.coverage import robust, spray_runs, sprayed_region
from ..geometry.footprint import erode
from ..io.atomic import atomic_path

FIELD_COLOUR = "#1f77b4"
ERODED_COLOUR = "#d62728"
SPRAY_COLOUR = "#2ca02c"
TRANSIT_COLOUR = "#555555"
LOW_COLOUR = "#9467bd"


def _outline(ax: Axes, geometry, **style) -> None:
    for polygon in getattr(geometry, "geoms", [geometry]):
        if polygon.is_empty:
            continue
        for ring in [polygon.exterior, *polygon.interiors]:
            xy = np.asarray(ring.coords)
            ax.plot(xy[:, 0], xy[:, 1], **style)
            style.pop("label", None)


def _fill(ax: Axes, geometry, **style) -> None:
    if geometry.is_empty:
        return
    # strips exactly 2r apart touch along a line; a hair of buffer merges them so the fill
    # rule does not leave the touching strips white
    minx, miny, maxx, maxy = geometry.bounds
    geometry = shapely.buffer(geometry, 1e-6 * max(maxx - minx, maxy - miny, 1.0), quad_segs=2)
    for polygon in getattr(geometry, "geoms", [geometry]):
        if polygon.is_empty or polygon.geom_type != "Polygon":
            continue
        polygon = shapely.orient_polygons(polygon)  # holes wind the other way: they stay clear
        rings = [np.asarray(polygon.exterior.coords), *[np.asarray(h.coords) for h in polygon.interiors]]
        path = MplPath.make_compound_path(*[MplPath(r, closed=True) for r in rings])
        ax.add_patch(PathPatch(path, **style))
        style.pop("label", None)
    ax.autoscale_view()


def _scale_bar(ax: Axes) -> None:
    x0, x1 = ax.get_xlim()
    span = (x1 - x0) / 5.0
    nice = 10 ** np.floor(np.log10(span))
    length = max(m * nice for m in (1, 2, 5) if m * nice <= span)
    bar = AnchoredSizeBar(
        ax.transData,
        length,
        f"{length:g} m",
        "lower right",
        pad=0.4,
        frameon=False,
        size_vertical=(x1 - x0) / 300,
    )
    ax.add_artist(bar)


def _draw_path(ax: Axes, plan: Plan, first_mission: bool) -> None:
    """One mission's transit legs, spray legs (low ones apart), start and end."""
    points, spray = plan.waypoints, plan.spray
    label = "transit (sprayer off)" if first_mission else None
    for k in np.flatnonzero(~spray):
        seg = points[k : k + 2]
        ax.plot(seg[:, 0], seg[:, 1], color=TRANSIT_COLOUR, lw=1.0, ls="--", label=label)
        label = None
    low = plan.altitudes < plan.altitude - 1e-9
    label = "spray leg" if first_mission else None
    for run in spray_runs(points, spray):
        ax.plot(run[:, 0], run[:, 1], color="black", lw=1.4, label=label)
        label = None
    label = f"spray leg below {plan.altitude:g} m" if first_mission else None
    for k in np.flatnonzero(spray & low[:-1] & low[1:]):
        ax.plot(points[k : k + 2, 0], points[k : k + 2, 1], color=LOW_COLOUR, lw=1.6, label=label)
        label = None
    ax.plot(*points[0], marker="^", ms=9, color="green", ls="none", label="start" if first_mission else None)
    ax.plot(
        *points[-1],
        marker="s",
        ms=8,
        color="purple",
        ls="none",
        label="end" if first_mission else None,
        fillstyle="none",
        mew=2,
    )


def draw_plan(
    ax: Axes, plan: Plan, title: str | None = None, show_spray: bool = True, legend: bool = True
) -> None:
    """Field (holes as inner rings), no-spray zones, eroded field, wetted area, and every
    mission's path (spray and transit legs apart), start and end."""
    field = plan.field.polygon
    if show_spray:
        wets = [
            sprayed_region(m.waypoints, m.spray, m.footprint, m.altitudes, m.altitude) for m in plan.missions
        ]
        wet = shapely.union_all(wets)
        _fill(ax, wet, color=SPRAY_COLOUR, alpha=0.15, lw=0, label="wetted")
        outside = robust(shapely.difference, wet, plan.field.target)
        _fill(ax, outside, color="orange", alpha=0.5, lw=0, label="sprayed off target")
    _outline(ax, field, color=FIELD_COLOUR, lw=1.6, ls="--", label="field M")
    for k, zone in enumerate(plan.field.no_spray):
        _fill(
            ax,
            zone,
            facecolor="none",
            edgecolor="red",
            hatch="//",
            lw=0.8,
            label="no-spray zone" if k == 0 else None,
        )
    _outline(ax, erode(field, plan.footprint), color=ERODED_COLOUR, lw=1.0, ls=":", label="eroded field M'")
    for number, mission in enumerate(plan.missions):
        _draw_path(ax, mission, number == 0)
        if len(plan.missions) > 1:
            ax.annotate(
                f"mission {number + 1}", mission.start, textcoords="offset points", xytext=(6, 6), fontsize=8
            )
    if not plan.footprint.is_circle and plan.spray.any():
        f = plan.footprint
        centre = plan.waypoints[int(np.argmax(plan.spray))]
        ax.add_patch(
            Ellipse(
                centre,
                2 * f.semi_x,
                2 * f.semi_y,
                angle=np.degrees(f.heading),
                fill=False,
                ec="green",
                lw=1.2,
                label="footprint (heading held)",
            )
        )
        nose = centre + f.semi_x * np.array([np.cos(f.heading), np.sin(f.heading)])
        ax.annotate("", nose, centre, arrowprops={"arrowstyle": "->", "color": "green"})
    ax.set_aspect("equal")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.margins(0.08)
    _scale_bar(ax)
    if title:
        ax.set_title(title, fontsize=10)
    if legend:
        ax.legend(loc="upper left", fontsize=7, framealpha=0.8, bbox_to_anchor=(1.01, 1.0))


def save_plan_png(plan: Plan, path: str | Path, title: str | None = None) -> Path:
    """Write a PNG of ``plan`` (atomically) and return its path."""
    fig = new_figure(figsize=(8, 6), dpi=120)
    ax = fig.subplots()
    draw_plan(ax, plan, title=title)
    fig.tight_layout()
    return save_figure(fig, path)


def new_figure(**kwargs) -> Figure:
    """A matplotlib Figure not registered with pyplot (freed when dropped)."""
    return Figure(**kwargs)


def save_figure(fig: Figure, path: str | Path) -> Path:
    """Save a figure as PNG through a temporary file."""
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    return Path(path)


def save_mission_png(plan: Plan, mission, path: str | Path) -> Path:
    """The mission as the autopilot will fly it: numbered waypoints (from the mission
    items themselves), where the sprayer is switched on and off, and the corner holds."""
    from ..vehicle.mavlink import mavlink

    fig = new_figure(figsize=(8, 7), dpi=120)
    ax = fig.subplots()
    draw_plan(ax, plan, title=f"mission: {len(mission.items)} items ({mission.firmware})", show_spray=False)
    position = None
    labelled = set()
    for seq, item in enumerate(mission.items):
        if item.frame != mavlink.MAV_FRAME_MISSION and (item.x or item.y) and seq > 0:
            position = plan.field.to_local(np.array([[item.x, item.y]]))[0]
            ax.annotate(
                str(seq), position, fontsize=6, color="navy", xytext=(3, 3), textcoords="offset points"
            )
            if item.command == mavlink.MAV_CMD_NAV_WAYPOINT and item.params[0] > 0:
                label = None if "hold" in labelled else "corner hold"
                labelled.add("hold")
                ax.plot(*position, marker="o", ms=7, mfc="none", mec="navy", ls="none", label=label)
        elif (
            item.command in (mavlink.MAV_CMD_DO_SPRAYER, mavlink.MAV_CMD_DO_SET_ACTUATOR)
            and position is not None
        ):
            on = (
                item.params[0] > 0
                if item.command == mavlink.MAV_CMD_DO_SPRAYER
                else np.nanmax([*item.params, item.x, item.y]) > 0
            )
            key = "on" if on else "off"
            ax.plot(
                *position,
                marker="v" if on else "x",
                ms=9,
                color="green" if on else "red",
                ls="none",
                label=None if key in labelled else f"sprayer {key}",
            )
            labelled.add(key)
    ax.legend(loc="upper left", fontsize=7, framealpha=0.8, bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    return save_figure(fig, path)


SORTIE_COLOURS = ["#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e", "#e6ab02", "#a6761d", "#666666"]


def save_sorties_png(plan: Plan, path: str | Path, title: str | None = None) -> Path:
    """Each sortie's sprayed legs in its own colour, transits dashed, the refill point."""
    fig = new_figure(figsize=(8, 6.5), dpi=120)
    ax = fig.subplots()
    _outline(ax, plan.field.polygon, color=FIELD_COLOUR, lw=1.6, ls="--", label="field M")
    for k, sortie in enumerate(plan.sorties):
        colour = SORTIE_COLOURS[k % len(SORTIE_COLOURS)]
        sub = sortie.plan
        wet = sprayed_region(sub.waypoints, sub.spray, sub.footprint, sub.altitudes, sub.altitude)
        _fill(ax, wet, color=colour, alpha=0.18, lw=0)
        label = f"sortie {k + 1}: {sortie.liquid:.1f} L, {sortie.time / 60:.1f} min"
        for run in spray_runs(sub.waypoints, sub.spray):
            ax.plot(run[:, 0], run[:, 1], color=colour, lw=1.3, label=label)
            label = None
        for j in np.flatnonzero(~sub.spray):
            seg = sub.waypoints[j : j + 2]
            ax.plot(seg[:, 0], seg[:, 1], color=colour, lw=0.8, ls="--")
    refill = plan.sorties[-1].plan.waypoints[0] if len(plan.sorties) > 1 else plan.start
    ax.plot(*refill, marker="P", ms=11, color="black", ls="none", label="refill / battery swap")
    ax.set_aspect("equal")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.margins(0.06)
    _scale_bar(ax)
    ax.set_title(title or f"{len(plan.sorties)} sorties", fontsize=10)
    ax.legend(loc="upper left", fontsize=7, framealpha=0.8, bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    return save_figure(fig, path)


def save_result_png(plan: Plan, path: str | Path) -> Path:
    """The plan's picture, titled with its field, method and radius: its sorties in colours
    when it is cut into several, else its path."""
    title = f"{plan.field.name}: {plan.method}, r = {plan.radius:.2f} m"
    if len(plan.sorties) > 1:
        return save_sorties_png(plan, path, title=f"{title}, {len(plan.sorties)} sorties")
    return save_plan_png(plan, path, title=title)
