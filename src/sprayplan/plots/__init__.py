"""PNG pictures of plans, missions and sorties (matplotlib without pyplot; axes in local
ENU metres)."""
