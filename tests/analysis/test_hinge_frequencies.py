r"""Frequency analyses of a hinged root (docs/model.md §3.10): chordwise, flapwise, coupled and Campbell.

Reference: a rigid uniform blade (length l, mass per length m) on a hinge at offset e from the spin axis,
with a hinge spring k, spinning at Omega. With the lag angle zeta, a point at distance s from the hinge is
at (e + s cos zeta, s sin zeta) in the rotating frame; Lagrange's equation is

    I_h zeta'' + k zeta + Omega^2 e S sin zeta = 0,   S = int m s ds = m l^2/2,  I_h = int m s^2 ds = m l^3/3,

so omega_lag^2 = (k + Omega^2 e S)/I_h = k/I_h + Omega^2 3e/(2l); out of the plane (flap angle beta, the
centrifugal force m Omega^2 (e + s) with arm s beta) omega_flap^2 = k/I_h + Omega^2 (1 + e S/I_h)
(W. Johnson, *Helicopter Theory*, Princeton 1980, §9.3 and §11.1: nu_zeta^2 = 3e/(2(1-e)) for R = e + l).
A large EI (E x 1e4) makes the blade rigid: the elastic modes sit ~100x higher in frequency, and the
rigid-mode error is O(omega^2/omega_elastic^2); seen ~2e-9, tolerance 1e-7 (a 0.5 % error in e S shows).
Timoshenko adds the round-off of the exact shear condensation K_A = K_AA - K_AC K_CC^-1 K_CA: entries of
order kappa G A l cancel to the rigid mode's stiffness I_h omega^2, so omega^2 carries
~eps kappa G A l/(I_h omega^2) (1.6e-6 for the spring case of this very stiff blade; seen 1.0e-6):
:func:`condensation_roundoff` adds ten times that to the tolerance.
"""

import numpy as np
import pytest

from samtb import Beam, Homogeneous, Hub, ModelOptions, TaperedSection, build_model
from samtb.analysis.bending import bending_problem_from_model
from samtb.analysis.coupled import coupled_modes, linearise
from samtb.model.root import RootCondition

L, E_OFFSET, OMEGA = 1.0, 0.2, 10.0
RIGID = Beam(L, TaperedSection(1e-3, 1e-7), Homogeneous(2700.0, 70e9 * 1e4))
FLEX = Beam(L, TaperedSection(1e-3, 1e-7), Homogeneous(2700.0, 70e9))
MASS = 2700.0 * 1e-3
S, I_H = MASS * L**2 / 2, MASS * L**3 / 3


def condensation_roundoff(model, stiffness):
    """10 eps kappa G A(0) l / stiffness for a Timoshenko model (module docstring), 0 otherwise."""
    if model.options.theory != "timoshenko":
        return 0.0
    kga = float(model.beam.properties(np.zeros(1)).shear_stiffness[0])
    return 10 * np.finfo(float).eps * kga * model.beam.length / stiffness


@pytest.mark.parametrize("theory", ["euler-bernoulli", "timoshenko"])
@pytest.mark.parametrize("k", [0.0, 3.0])
def test_rigid_hinged_blade_lag_and_flap(theory, k):
    model = build_model(RIGID, Hub(E_OFFSET), ModelOptions(theory=theory, modes=6), root=RootCondition("hinged", k))
    lag = (k + OMEGA**2 * E_OFFSET * S) / I_H
    flap = k / I_H + OMEGA**2 * (1 + E_OFFSET * S / I_H)
    chord = bending_problem_from_model(model, "chordwise").solve(OMEGA, 2).frequencies[0]
    out = bending_problem_from_model(model, "flapwise").solve(OMEGA, 2).frequencies[0]
    tol = 1e-7 + condensation_roundoff(model, I_H * lag)
    assert abs(chord**2 / lag - 1) < tol
    assert abs(out**2 / flap - 1) < tol
    coupled = coupled_modes(linearise(model, OMEGA), 2).frequencies[0]
    assert abs(coupled**2 / lag - 1) < tol


@pytest.mark.parametrize("theory", ["euler-bernoulli", "timoshenko"])
def test_zero_offset_no_spring(theory):
    """e = 0, k = 0 (a flexible beam): the rigid rotation about the spin axis is neutral in the plane
    (omega = 0: its omega^2 is round-off, <= 1e-12 of the next) and is the exact flap mode w = s out of
    the plane (-(N w')' = rho A Omega^2 s, so omega = Omega): seen 2e-16 (EB), 4e-11 (Timoshenko: the
condensation round-off of the module docstring); tolerance 1e-12 plus that bound."""
    model = build_model(FLEX, Hub(0.0), ModelOptions(theory=theory, modes=6), root=RootCondition("hinged"))
    chord = bending_problem_from_model(model, "chordwise").solve(OMEGA, 2).eigenvalues
    assert abs(chord[0]) <= 1e-12 * chord[1]
    flap = bending_problem_from_model(model, "flapwise").solve(OMEGA, 2).frequencies
    assert abs(flap[0] / OMEGA - 1) < 1e-12 + condensation_roundoff(model, I_H * OMEGA**2)


def test_hinge_damper_in_the_coupled_modes():
    """The coupled analysis carries D = c g g^T: for the rigid blade with lag spring and damper the lag mode is
    I_h zeta'' + c zeta' + (k + Omega^2 e S) zeta = 0, so omega_n^2 = (k + Omega^2 e S)/I_h and
    zeta = c/(2 sqrt(I_h (k + Omega^2 e S))) (tolerance 1e-6: the rigid-blade error above, and the
    O(c) coupling of the damper with the elastic modes ~100x higher); the chordwise problem ignores damping."""
    k, c = 3.0, 0.05
    model = build_model(RIGID, Hub(E_OFFSET), ModelOptions(theory="euler-bernoulli", modes=6),
                        root=RootCondition("hinged", k, c))
    stiff = k + OMEGA**2 * E_OFFSET * S
    modes = coupled_modes(linearise(model, OMEGA), 2)
    assert abs(modes.natural_frequencies[0] ** 2 / (stiff / I_H) - 1) < 1e-6
    zeta = c / (2 * np.sqrt(I_H * stiff))
    assert abs(modes.damping_ratios[0] / zeta - 1) < 1e-6


def test_campbell_of_the_articulated_example():
    """The Campbell diagram of examples/articulated_blade.toml (hinge spring kept, damper left out as the
    structural damping is): its lowest branch is the coupled lag frequency at every speed (to 1e-9)."""
    from pathlib import Path

    import samtb
    from samtb.analysis.campbell import campbell

    case = samtb.load_case(Path(__file__).parents[2] / "examples" / "articulated_blade.toml")
    diagram = campbell(case, count=2, speeds=[0.0, 10.0, 20.0], refine=False)
    undamped = build_model(case.beam, case.hub, case.options, root=RootCondition("hinged", case.options.root.stiffness))
    for i, w in enumerate(diagram.speeds):
        ref = coupled_modes(linearise(undamped, w), 1).frequencies[0]
        assert abs(diagram.frequencies[i, 0] / ref - 1) < 1e-9
