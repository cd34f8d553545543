"""Pure geometry in the field's local ENU frame (x east, y north, metres; angles in
radians): polylines and rings, erosion and opening by a footprint, rotating calipers,
sweeps of parallel lines, monotone decomposition, shortest paths inside a region, task
order, elliptical footprints, the ground a footprint wets along a path, and the conversion
between WGS84 and the local frame. Imports nothing of sprayplan but its errors."""
