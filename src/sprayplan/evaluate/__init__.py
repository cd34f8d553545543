"""The judge: every figure of a plan computed from its geometry alone (DESIGN.md, "How a
plan is judged")."""

from .figures import Figures, Flight, evaluate, evaluate_flights, evaluate_path

__all__ = ["Figures", "Flight", "evaluate", "evaluate_flights", "evaluate_path"]
