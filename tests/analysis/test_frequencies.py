"""Frequencies of a case (samtb.analysis.frequencies): dimensional and dimensionless cases, tables, errors."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from analysis_helpers import check
from samtb.analysis.frequencies import case_frequencies
from samtb.io.case import case_from_dict, load_case


def test_dimensional_and_dimensionless_agree():
    """The Kane beam (examples/kane.toml) in rad/s and as a [dimensionless] case with S = l/sqrt(I/A) and
    E/(kappa G) = 2(1 + nu)/kappa must give the same dimensionless frequencies for all three models:
    omega sqrt(rho A l^4/(E I)) at lambda = Omega sqrt(rho A l^4/(E I)). Both go through the same code with
    different scalings, so rtol = 1e-8 (Newton and eigen round-off at slenderness 754).
    """
    case = load_case("examples/kane.toml")
    b = case.beam
    p = b.properties(np.zeros(1))
    scale = np.sqrt(p.mass[0] * b.length**4 / p.bending_stiffness[0])
    s = b.length / np.sqrt(b.section.second_moment / b.section.area)
    ratio = (p.axial_stiffness[0] / p.shear_stiffness[0])
    dcase = case_from_dict({"dimensionless": {"slenderness": float(s), "modulus_ratio": float(ratio),
                                              "speeds": [0.0, 20.0]},
                            "model": {"theory": "timoshenko", "modes": case.options.modes}}, "kane_dl")
    for model in ("bending", "flapwise", "coupled"):
        dim = case_frequencies(case, model=model, count=3, speeds=[0.0, 20.0 / scale])
        dls = case_frequencies(dcase, model=model, count=3)
        assert not dim.dimensionless and dls.dimensionless
        check(dim.frequencies * scale, dls.frequencies, rtol=1e-8)
        check(dim.frequencies_hz, dim.frequencies / (2 * np.pi), rtol=1e-15)


def test_case_frequencies_table_and_errors():
    """FrequencyTable contract: shapes (n_speeds, K), ascending frequencies, mode shapes with unit maximum and a
    non-negative tip; bad input raises CaseError naming the key."""
    from samtb.io.case import CaseError

    case = load_case("examples/table3_dimensionless.toml")
    t = case_frequencies(case, count=4)
    assert t.frequencies.shape == (3, 4) and t.dimensionless and t.columns == ["speed", "mode", "frequency"]
    assert np.all(np.diff(t.frequencies, axis=1) > 0)
    assert t.shapes.shape == (3, 4, t.xi.size)
    check(np.abs(t.shapes).max(axis=2), 1.0, atol=1e-12)
    assert np.all(t.shapes[:, :, -1] >= 0) and np.all(t.shapes[:, :, 0] == 0)
    with pytest.raises(CaseError, match=r"^count = "):
        case_frequencies(case, count=11)
    with pytest.raises(CaseError, match="dimensionless.slenderness"):
        case_frequencies(case, model="coupled")
    bad = case_from_dict({"dimensionless": {"mass": [1.0, -2.0]}, "model": {"theory": "euler-bernoulli"}})
    with pytest.raises(CaseError, match="dimensionless.mass"):
        case_frequencies(bad)
    ts = case_from_dict({"dimensionless": {"slenderness": 30.0}, "model": {"theory": "timoshenko"}})
    with pytest.raises(CaseError, match="dimensionless.modulus_ratio"):
        case_frequencies(ts)
    hy = dataclasses.replace(case, options=dataclasses.replace(case.options, theory="hybrid"))
    with pytest.raises(CaseError, match="model.theory"):
        case_frequencies(hy)


def test_errors_name_arguments_not_flags():
    """The library names its arguments (count, speeds, model, reference), never a command-line flag."""
    from samtb.analysis.campbell import campbell
    from samtb.common.errors import CaseError

    case = load_case("examples/table3_dimensionless.toml")
    for kwargs, key in ((dict(count=11), "count"), (dict(speeds=[-1.0]), "speeds"), (dict(model="edgewise"), "model"),
                        (dict(reference="deformed"), "reference")):
        with pytest.raises(CaseError) as err:
            case_frequencies(case, **kwargs)
        assert err.value.key == key and not str(err.value).startswith("-")
    with pytest.raises(CaseError) as err:
        campbell(case, model="bending", engine_orders=(0,))
    assert err.value.key == "engine_orders"


def test_frequencies_over_speeds_and_the_deprecated_sweep():
    """frequencies_over_speeds is the new name of vibration.sweep; the old one still works and warns."""
    from samtb.analysis import vibration
    from samtb.analysis.frequencies import case_system, frequencies_over_speeds

    system = case_system(load_case("examples/table3_dimensionless.toml"))
    new = frequencies_over_speeds(system, "bending", [0.0, 2.0], 3)
    with pytest.warns(DeprecationWarning, match="frequencies_over_speeds"):
        old = vibration.sweep(system, "bending", [0.0, 2.0], 3)
    for a, b in zip(new, old):
        assert np.array_equal(a.frequencies, b.frequencies)


def test_one_discretisation_for_every_model():
    """A case gives one ModelOptions (with [dimensionless] rotary_inertia folded in), and the bending and
    coupled problems are both built from it by build_model."""
    from samtb.analysis.frequencies import case_bending_problem, case_model, case_system

    case = case_from_dict({"dimensionless": {"slenderness": 30.0, "modulus_ratio": 3.059, "rotary_inertia": True,
                                             "speeds": [0.0, 3.0]},
                           "model": {"theory": "timoshenko", "modes": 6, "root_grading": 2.0}})
    system = case_system(case, "flapwise")
    assert system.rotary_inertia and system.options.rotary_inertia and not case.options.rotary_inertia
    assert system.options == dataclasses.replace(case.options, rotary_inertia=True)
    bend = case_bending_problem(system, "flapwise")
    assert bend.model.options == system.options == case_model(system).options
    model = bend.model
    assert bend.size == model.n_alpha + model.n_condensed      # rotary inertia with shear keeps C dynamic


def test_registry_is_the_cli_choice_list():
    """The vibration models and references are listed once (samtb.analysis.registry); the CLI choices are built from it."""
    from samtb.analysis import registry
    from samtb.analysis.vibration import MODELS, REFERENCES
    from samtb.cli import vibration as cli

    assert MODELS == registry.MODELS == ("bending", "coupled", "flapwise")
    assert REFERENCES == registry.REFERENCES == ("steady", "undeformed")
    assert tuple(cli.MODEL_CHOICE.choices) == MODELS and tuple(cli.ABOUT_CHOICE.choices) == REFERENCES
    assert {m.plane for m in registry.VIBRATION_MODELS.values()} == set(registry.PLANES) | {None}
