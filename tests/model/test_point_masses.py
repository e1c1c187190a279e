"""Point masses in the equations of motion (docs/model.md §3.8) against an independent evaluation of the energies.

The reference is the fine-grid one of tests/model/test_model.py (Simpson's rule on 4001 points,
velocities by the complex step), extended by the point masses' kinetic energy
T_p = 1/2 m |v_c|^2 + 1/2 J (theta_dot + psi_dot(s_p))^2 with the centre
c = r(s_p) + d (cos psi, sin psi)(s_p) read off the grid at s_p (a grid point). Same tolerances
and reasons as there: the reference is accurate to ~1e-12 (grid) and ~1e-9 (outer differences);
1e-7 is far below any wrong term (a missing offset term or a factor 2 is O(1e-2) or more here).
"""

import numpy as np
import pytest

from samtb import Hub, ModelOptions, PointMass, build_model
from tests.model.test_model import Reference, _beam, _state

# four of the eight variants of tests/model/test_model.py: shear condensed and dynamic, the paper basis, hybrid
CASES = [("timoshenko", "default", False), ("timoshenko", "default", True), ("euler-bernoulli", "paper", True),
         ("hybrid", "default", False)]

MASSES = (PointMass(1.6, 2.5, moment_of_inertia=0.2, offset=0.3), PointMass(4.0, 1.2, 0.05, 0.1))


class PointReference(Reference):
    def kinetic(self, q, v):
        t = super().kinetic(q, v)
        thd, qd = v[0], v[1:]
        h = 1e-30
        qc = q + 1j * h * qd
        x, y = self.position(qc)
        psi = self.psi_gamma(qc)[0]
        for p in self.m.point_masses:
            i = int(round(p.position / self.m.beam.length * (self.s.size - 1)))
            cx, cy = x[i] + p.offset * np.cos(psi[i]), y[i] + p.offset * np.sin(psi[i])
            vx = cx.imag / h - thd * cy.real
            vy = cy.imag / h + thd * cx.real
            t += 0.5 * p.mass * (vx**2 + vy**2) + 0.5 * p.moment_of_inertia * (thd + psi[i].imag / h) ** 2
        return t


@pytest.fixture(params=CASES, ids=lambda c: "-".join(str(x) for x in c))
def model(request):
    theory, basis, rot = request.param
    return build_model(_beam(), Hub(0.5, 3.0), ModelOptions(theory=theory, modes=4, basis=basis, rotary_inertia=rot),
                       point_masses=MASSES)


def test_positions_are_element_boundaries_and_exact(model):
    """r(s_p) from the summed element weights equals the deformed axis integrated by its own Gauss rule on [0, s_p]."""
    assert np.any(np.abs(model.quadrature.breaks - 0.4) < 1e-14)
    q, _, _ = _state(model)
    pk = model.point_mass_kinematics(q)
    _, x, y = model.shape(q, [0.4, 1.0])
    d = np.array([p.offset for p in MASSES])
    ref = PointReference(model)
    _, _, c = ref.coefficients(q)
    psi = ref.psi_gamma(q)[0][[1600, 4000]]
    assert np.allclose(pk.psi, psi, rtol=1e-12, atol=1e-14)
    assert np.allclose(pk.x, x + d * np.cos(psi), rtol=1e-12) and np.allclose(pk.y, y + d * np.sin(psi), rtol=1e-10)


def test_mass_matrix_is_hessian_of_kinetic_energy(model):
    ref = PointReference(model)
    q, _, _ = _state(model)
    mass, _ = model.mass_and_bias(q, np.zeros(model.n), 0.0)
    n1 = model.n + 1
    e = np.eye(n1)
    t = np.array([ref.kinetic(q, e[i]) for i in range(n1)])
    hess = np.array([[ref.kinetic(q, e[i] + e[j]) - t[i] - t[j] for j in range(n1)] for i in range(n1)])
    assert np.allclose(mass, mass.T, rtol=0, atol=1e-14 * np.abs(mass).max())
    err = np.abs(mass - hess) / (1e-9 * np.abs(mass).max() + 1e-7 * np.abs(hess))
    assert err.max() <= 1.0
    bare = build_model(model.beam, model.hub, model.options).mass_and_bias(q, 0 * q, 0.0)[0]
    assert mass[0, 0] - bare[0, 0] > 0.5 * 1.2 * 4.5**2   # the masses are really in it (beam-only differs)


def test_bias_is_lagrange_expression(model):
    """h = (d^2T/dv dq) v - dT/dq + dU/dq at zero accelerations, by central differences."""
    ref = PointReference(model)
    q, qd, thd = _state(model)
    v = np.concatenate([[thd], qd])
    n, n1 = model.n, model.n + 1
    d = 1e-5
    e = np.eye(n1)

    def grad_v(qq):
        return np.array([(ref.kinetic(qq, v + e[i]) - ref.kinetic(qq, v - e[i])) / 2 for i in range(n1)])

    ddt = (grad_v(q + d * qd) - grad_v(q - d * qd)) / (2 * d)
    eq = np.eye(n)
    dtdq = np.array([(ref.kinetic(q + d * eq[k], v) - ref.kinetic(q - d * eq[k], v)) / (2 * d) for k in range(n)])
    expected = ddt.copy()
    expected[1:] += -dtdq
    _, h = model.mass_and_bias(q, qd, thd)
    inertial = h.copy()
    inertial[1:] -= model.stiffness @ q
    assert np.max(np.abs(inertial - expected)) <= 1e-7 * np.abs(expected).max()


def test_batch_equals_single_states(model):
    q, qd, thd = _state(model)
    qs, qds = np.stack([q, 0.5 * q]), np.stack([qd, -qd])
    mb, hb = model.mass_and_bias(qs, qds, np.array([thd, 0.3]))
    for i, w in enumerate((thd, 0.3)):
        m1, h1 = model.mass_and_bias(qs[i], qds[i], w)
        assert np.allclose(mb[i], m1, rtol=1e-13, atol=1e-13 * np.abs(m1).max())
        assert np.allclose(hb[i], h1, rtol=1e-12, atol=1e-12 * np.abs(h1).max())


def test_centrifugal_hessian_matches_differences(model):
    """The relative-rest tangent with point masses: dh_q/dq at qdot = 0 by central differences of mass_and_bias."""
    from samtb.solve.statics import relative_rest_tangent

    q, _, _ = _state(model, seed=4)
    speed = 2.3
    _, kt, _, _ = relative_rest_tangent(model, q, speed)
    kt = kt - model.stiffness     # compare the centrifugal part only: K (EA ~ 1e8 N) would hide it
    d = 1e-4     # h holds K q ~ 1e7: a smaller step loses digits to round-off; truncation ~d^2 ~ 1e-8 relative
    z = np.zeros(model.n)
    fd = np.column_stack([(model.mass_and_bias(q + d * e, z, speed)[1][1:] - model.mass_and_bias(q - d * e, z, speed)[1][1:])
                          / (2 * d) for e in np.eye(model.n)]) - model.stiffness
    assert np.max(np.abs(kt - fd)) <= 1e-6 * np.abs(fd).max()


def test_no_point_masses_is_bit_identical():
    beam = _beam()
    opts = ModelOptions(modes=4)
    a, b = build_model(beam, Hub(0.5, 3.0), opts), build_model(beam, Hub(0.5, 3.0), opts, point_masses=())
    q, qd, thd = _state(a)
    ma, ha = a.mass_and_bias(q, qd, thd)
    mb, hb = b.mass_and_bias(q, qd, thd)
    assert np.array_equal(ma, mb) and np.array_equal(ha, hb)
    assert np.array_equal(a.quadrature.xi, b.quadrature.xi)


@pytest.mark.parametrize("kwargs", [dict(position=0.0, mass=1.0), dict(position=1.0, mass=-1.0),
                                    dict(position=1.0, mass=1.0, offset=-0.1),
                                    dict(position=float("nan"), mass=1.0),
                                    dict(position=1.0, mass=1.0, moment_of_inertia=float("inf"))])
def test_bad_point_mass(kwargs):
    with pytest.raises(ValueError):
        PointMass(**kwargs)


def test_beyond_the_tip():
    with pytest.raises(ValueError, match="beyond the tip"):
        build_model(_beam(), point_masses=(PointMass(4.1, 1.0),))
