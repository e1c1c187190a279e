"""Foundations that every stage may import: errors that name case keys, atomic files, the CSV writer.

Imports nothing else from samtb, so the stages above it (model -> solve -> analysis -> sweep ->
io -> reproduce -> cli) can all use it without an import reaching back up.
"""
