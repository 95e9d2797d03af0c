"""The application layer: the ``navopt`` command line (:mod:`.cli`, :mod:`.compare_cli`), the demo, the named
suites of instances for :func:`solvers.compare` and JSON serialisation of models."""
