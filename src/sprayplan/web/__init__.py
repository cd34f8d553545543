"""The map page: a local web server (Starlette on uvicorn) and the page it serves (Leaflet,
vendored), where an operator draws or drops a field, sets the sprinkler and the vehicle,
sees the plan, downloads its mission files or uploads the mission to a vehicle.

:mod:`.app` answers the page's requests, :mod:`.layers` turns a plan into what the map
draws; ``static/`` is the page itself.
"""
