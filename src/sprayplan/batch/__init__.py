"""Many fields at once: one task per field, run in this process or on a Dask cluster
(:mod:`.tasks`); a batch of fields planned into a folder each, with a summary, resumable
(:mod:`.job`, :mod:`.run`)."""
