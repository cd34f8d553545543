"""The data every stage shares: the validated :class:`~sprayplan.core.field.Field`, the
:class:`~sprayplan.core.plan.Plan` a planner returns, and the sprinkler model."""
