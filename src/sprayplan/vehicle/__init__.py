"""The vehicle: flight limits and the flight-time model, the autopilot's own behaviour
(corners, speed profile, sprayer logic), tank and battery sorties, MAVLink mission items
and their upload."""
