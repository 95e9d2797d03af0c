"""Back-end modules.  Each declares ``BACKENDS`` (a list of :class:`solvers.registry.Backend`) and
imports its native package only inside functions.  Native statuses map to :class:`solvers.Status`
through one table per module."""
