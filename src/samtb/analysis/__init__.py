"""Stage 3: analyses of a model: free vibration, Campbell diagrams, the Exudyn cross-check.

Imports :mod:`samtb.model`, :mod:`samtb.solve` and :mod:`samtb.common` only; an analysis takes a
model (or a validated case) and returns an immutable record, never a file or a flag.
"""
