"""Stage 3: analyses of a model: free vibration, Campbell diagrams, the Exudyn cross-check.

Imports :mod:`samtb.model`, :mod:`samtb.solve` and :mod:`samtb.common` only; an analysis takes a
model (or a validated case) and returns an immutable record (plus, for a Campbell diagram, the CSV
writers of that record, through :func:`samtb.common.files.write_csv`); plots are :mod:`samtb.io.plotting`'s.
Errors name arguments and case keys, never command-line flags.

* :mod:`~samtb.analysis.bending` -- the chordwise and flapwise bending-only eigenproblems;
* :mod:`~samtb.analysis.coupled` -- the planar model linearised about its steady state, MAC;
* :mod:`~samtb.analysis.frequencies` -- a case's frequencies over speeds (dimensionless or dimensional);
* :mod:`~samtb.analysis.campbell` -- Campbell diagrams: branches tracked by shape, events, critical speeds;
* :mod:`~samtb.analysis.crosscheck` -- the independent Exudyn model;
* :mod:`~samtb.analysis.registry` -- the choice lists (vibration models, planes, references);
* :mod:`~samtb.analysis.shapes` -- the mode-shape grid and normalisation the eigenproblems share;
* :mod:`~samtb.analysis.vibration` -- the public names of the first three in one module (samtb 0.1's ``samtb.vibration``).

Every vibration problem is built from the time model (:func:`samtb.model.equations.build_model`) of
one :class:`~samtb.model.equations.ModelOptions`.
"""
