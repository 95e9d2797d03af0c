"""Exceptions for misuse and bugs; outcomes of solving are statuses (:class:`solvers.Status`)."""


class SolverError(RuntimeError):
    """Raised by :meth:`solvers.Result.ensure_optimal` when a result is not optimal."""


class BackendUnavailable(ImportError):
    """The back-end's package is not installed; the message says which extra installs it."""


class UnsupportedForm(TypeError):
    """The back-end (or method) cannot take this form or model."""


class VerificationError(AssertionError):
    """A method claimed a feasible solution that fails the model's ``verify()`` — always a bug."""
