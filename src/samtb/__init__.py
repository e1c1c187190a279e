"""samtb: rigid-flexible coupling dynamics of rotating FGM tapered Timoshenko beams (SAMTB).

The package is laid out by stage, and data flows one way through them (README, "Architecture"):

=====================  ==================================================================
:mod:`samtb.common`    errors that name case keys, atomic files, the one CSV writer
:mod:`samtb.model`     the description (beam, sections, materials, hub motion) and its
                       discretisation (bases, quadrature, the equations from the energies)
:mod:`samtb.solve`     time integration (Radau IIA, compiled kernels), steady states, results
:mod:`samtb.analysis`  free vibration, Campbell diagrams, the Exudyn cross-check
:mod:`samtb.io`        case files and their schema, plots, animation
:mod:`samtb.sweep`     parameter studies: schema, plan, parallel execution, store, dataset
:mod:`samtb.reproduce` the paper's figures and tables, with verdicts
:mod:`samtb.cli`       the ``samtb`` command
=====================  ==================================================================

A module imports only from its own stage and the stages listed above it.
"""

__version__ = "0.1.0"

from samtb import _compat  # noqa: E402,F401  (old flat module names, deprecated)
from samtb.api import linearise, model_of, simulate  # noqa: E402
from samtb.analysis.statespace import StateSpaceModel  # noqa: E402
from samtb.common.errors import CaseError, SimulationError  # noqa: E402
from samtb.io.case import Case, case_from_dict, load_case  # noqa: E402
from samtb.model.attachments import PointMass  # noqa: E402
from samtb.model.beam import Beam, Hub  # noqa: E402
from samtb.model.equations import Model, ModelOptions, build_model  # noqa: E402
from samtb.model.loads import Loads  # noqa: E402
from samtb.model.materials import FunctionMaterial, Homogeneous, Polynomial, PowerLaw  # noqa: E402
from samtb.model.motion import CallableMotion, ConstantSpeed, FreeHub, SpinUp, TabulatedMotion  # noqa: E402
from samtb.model.sections import FunctionSection, TabulatedSection, TaperedSection  # noqa: E402
from samtb.solve.integrate import Tolerances, simulate_model, steady_state  # noqa: E402
from samtb.solve.results import SimulationResult  # noqa: E402

__all__ = [
    "Beam", "Hub", "Case", "CaseError", "case_from_dict", "load_case", "model_of", "simulate", "linearise",
    "StateSpaceModel",
    "SimulationError", "Tolerances", "simulate_model", "steady_state", "FunctionMaterial", "Homogeneous",
    "Polynomial", "PowerLaw", "Model", "ModelOptions", "build_model", "CallableMotion", "ConstantSpeed",
    "FreeHub", "SpinUp", "TabulatedMotion", "SimulationResult", "FunctionSection", "TabulatedSection", "TaperedSection",
    "PointMass",
]
__all__ += ["Loads"]
