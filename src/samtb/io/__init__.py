"""Stage 4: the user's files: case files (TOML, validated), plots and animations.

:mod:`~samtb.io.case` turns a TOML case into the library's objects, naming the offending key of
any bad value; :mod:`~samtb.io.plotting` and :mod:`~samtb.io.animation` draw results. May import
the stages above it (model, solve, analysis); the CSV writer itself is :mod:`samtb.common.files`.
"""
