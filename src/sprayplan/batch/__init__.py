"""Many fields at once: one task per field, run in this process or on a Dask cluster
(:mod:`.tasks`); a batch of fields planned into a folder each, with a summary, resumable
(:mod:`.job`, :mod:`.run`)."""

FORMAT_FILES = {
    "geojson": "plan.geojson",
    "waypoints": "mission.waypoints",
    "plan": "mission.plan",
    "fence": "mission.fence",
    "fen": "mission.fen",
    "kml": "plan.kml",
    "png": "plan.png",
    "dose": "dose.png",
}
"""Each output format a batch can write, and its file in the field's folder; ``dose`` also
fills the summary's ``dose_cv`` (the dose of the planned paths: a raster per field, so it is
asked for, not done by default)."""
DEFAULT_FORMATS = ("geojson", "waypoints", "plan", "png")
