"""Stage 2: solving the discretised model in time and at rest.

:mod:`~samtb.solve.integrate` (the time simulation, with two engines), :mod:`~samtb.solve.radau`
(Radau IIA compiled with numba), :mod:`~samtb.solve.kernels` (the compiled right-hand side and
outputs), :mod:`~samtb.solve.statics` (steady states, static loads), :mod:`~samtb.solve.results`
(the sampled :class:`~samtb.solve.results.SimulationResult`). Imports :mod:`samtb.model` and
:mod:`samtb.common` only.
"""
