"""Stage 5: parameter studies: study files, the plan of cases, parallel execution, the store, the dataset.

Imports the stages above it: model, solve, analysis and the case files of :mod:`samtb.io`.
"""

from samtb.sweep.study import *  # noqa: F401,F403
