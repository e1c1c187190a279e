r"""Linear state-space models of the free hub and its beam, for control design (issue 11 part 5).

The system is the FREE hub (the hub angle :math:`\theta` a coordinate, ``hub.moment_of_inertia``
:math:`J_h` in the mass matrix) carrying the beam. The equations of motion of
:meth:`samtb.model.equations.Model.mass_and_bias`,

.. math::

    \mathcal M(q)\begin{pmatrix}\ddot\theta\\ \ddot q\end{pmatrix} + h(q, \dot q, \dot\theta)
    = \begin{pmatrix}\tau\\ 0\end{pmatrix} + J_F(q)^T F ,

are linearised about a state of relative rest: ``about="rest"`` (:math:`q = 0`,
:math:`\dot\theta = 0`) or ``about="steady"`` (the steady stretched equilibrium :math:`q_s` at the
hub speed :math:`\Omega`, :func:`samtb.solve.statics.steady_state`; the hub angle is then the
deviation from :math:`\Omega t` and the hub rate the deviation from :math:`\Omega`). With the
perturbation :math:`x = (\delta\theta, \delta q)`, at relative rest (:math:`\dot q = 0`,
:math:`\ddot\theta = \ddot q = 0`, :math:`h(q_s, 0, \Omega) = 0`):

.. math::

    M\ddot x + (G + C)\dot x + Kx = B_\tau\,\delta\tau + B_F\,\delta F,

* :math:`M = \mathcal M(q_s)` (the term :math:`\partial\mathcal M/\partial q\,\ddot x_s` vanishes);
* :math:`K = \mathrm{diag}(0, K_t)`, :math:`K_t = \partial h_q/\partial q` the tangent stiffness of
  :func:`samtb.solve.statics.relative_rest_tangent` (elastic + centrifugal); the hub row and column are
  zero because :math:`h` does not depend on :math:`\theta` and, at :math:`\dot q = 0`,
  :math:`h_\theta = \int\rho A\,(x b_y - y b_x)\,ds = \int\rho A\,(-\Omega^2xy + \Omega^2yx)\,ds = 0` for every :math:`q`;
* the gyroscopic matrix from the Coriolis terms :math:`b_x \ni -2\dot\theta\dot y`,
  :math:`b_y \ni 2\dot\theta\dot x` and the centrifugal terms :math:`-\dot\theta^2(x, y)` of the bias:

  .. math::

      G = \begin{pmatrix} 0 & 2\Omega c^T\\ -2\Omega c & G_{qq}\end{pmatrix},\qquad
      c = \int\rho A\,(J_x^Tx + J_y^Ty)\,ds,\qquad
      G_{qq} = 2\Omega\int\rho A\,(J_y^TJ_x - J_x^TJ_y)\,ds,

  skew-symmetric (:math:`\partial h_\theta/\partial\dot q = 2\Omega c^T`,
  :math:`\partial h_q/\partial\dot\theta = -2\Omega c`; :math:`G_{qq}` is
  :func:`samtb.analysis.coupled.linearise`'s); the convective terms are quadratic in :math:`\dot q`
  and drop out;
* :math:`C = \mathrm{diag}(0, \eta K_0)` the Kelvin–Voigt structural damping (``[model]``
  ``retardation_time`` :math:`\eta`, docs/model.md §3.7);
* :math:`B_\tau = e_\theta`; the tip force :math:`F` acts at the tip along the floating
  :math:`y` axis (normal to the undeformed beam; at the reference the tip slope is zero, so this is
  also the normal to the deformed beam to first order). Its generalised force is the virtual work
  :math:`F\,\delta y_\mathrm{in}` of the inertial tip displacement: :math:`B_F = (x_\mathrm{tip},
  \partial y_\mathrm{tip}/\partial q)^T`, the hub entry being its moment about the hub axis.

First-order form with the state :math:`z = (x, \dot x)`:

.. math::

    A = \begin{pmatrix}0 & I\\ -M^{-1}K & -M^{-1}(G + C)\end{pmatrix},\qquad
    B = \begin{pmatrix}0\\ M^{-1}[B_\tau\ B_F]\end{pmatrix},

outputs the hub angle and rate, the tip transverse deflection
:math:`v_\mathrm{tip} = y(l)` linearised (:meth:`Model.tip_jacobian`; the time simulation's
``v_tip``) and the elastic root bending moment :math:`EI(0)\psi'(0)` (the simulation's
``root_bending_moment_elastic``); :math:`D = 0`. All are deviations from the reference
(:attr:`StateSpaceModel.output_reference`).

Modal truncation (``modes=K``): the real modes of the undamped, non-gyroscopic problem
:math:`K\phi = \omega^2M\phi` (``scipy.linalg.eigh``), mass-normalised
(:math:`\Phi^TM\Phi = I`); the rigid-body mode (:math:`\omega = 0`, :math:`\phi_0 \propto e_\theta`)
and the K lowest flexible modes are kept and the equations projected on them (Galerkin,
:math:`x = \Phi\eta`, no static correction):
:math:`\ddot\eta + \Phi^T(G + C)\Phi\dot\eta + \Lambda\eta = \Phi^T[B_\tau\ B_F]u`. About rest the
damping is proportional (:math:`C = \eta K`), so the retained poles are exactly the full model's lowest
ones; at a speed the gyroscopic coupling with the dropped modes is lost (an approximation that converges
with K). The DC gain from a tip force to the tip deflection keeps only the retained modes'
flexibility (no static correction).
"""

from __future__ import annotations

from dataclasses import dataclass
from numbers import Real

import numpy as np
import scipy.linalg

from samtb.analysis.coupled import linearise as _coupled_linearise
from samtb.common.errors import CaseError
from samtb.common.files import atomic_write
from samtb.model.equations import Model

__all__ = ["StateSpaceModel", "ABOUT", "state_space", "frequency_response", "default_frequencies", "load_npz"]

#: The states a linear model can be taken about: relative rest at zero speed, or the steady state at a speed.
ABOUT = ("rest", "steady")

_OUTPUTS = (("theta", "rad"), ("theta_dot", "rad/s"), ("v_tip", "m"), ("root_bending_moment_elastic", "N m"))
_INPUTS = (("torque", "N m"), ("tip_force", "N"))


@dataclass(frozen=True, eq=False)
class StateSpaceModel:
    r"""A linear time-invariant model :math:`\dot z = Az + Bu`, :math:`y = Cz + Du` in SI units.

    ``state_names``/``state_units``, ``input_names``/``input_units`` and
    ``output_names``/``output_units`` label the rows and columns. The states, inputs and outputs are
    deviations from the reference: ``reference_state`` is the full state
    :math:`(\theta, q, \dot\theta, \dot q)` about which the model was taken (the hub angle of the
    reference is 0 at t = 0 and grows as :math:`\Omega t`), ``speed`` the hub speed
    :math:`\Omega` [rad/s] and ``output_reference`` the outputs there (zero about rest).
    ``about`` is "rest" or "steady", ``modes`` the number of flexible modes kept (None: the full
    model in the model's coordinates), ``natural_frequencies`` [rad/s] the undamped frequencies of
    the modes of the free-hub problem :math:`K\phi = \omega^2M\phi` (rigid-body mode first, 0).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    state_names: tuple[str, ...]
    state_units: tuple[str, ...]
    input_names: tuple[str, ...]
    input_units: tuple[str, ...]
    output_names: tuple[str, ...]
    output_units: tuple[str, ...]
    reference_state: np.ndarray
    output_reference: np.ndarray
    speed: float
    about: str
    modes: int | None
    natural_frequencies: np.ndarray
    name: str = "samtb"

    @property
    def n_states(self) -> int:
        return self.A.shape[0]

    def poles(self) -> np.ndarray:
        """Eigenvalues of ``A`` [1/s], sorted by modulus then imaginary part."""
        lam = np.linalg.eigvals(self.A)
        return lam[np.lexsort((lam.imag, np.round(np.abs(lam), 12)))]

    def input_index(self, name: str) -> int:
        return self.input_names.index(name)

    def output_index(self, name: str) -> int:
        return self.output_names.index(name)

    def frequency_response(self, omega) -> np.ndarray:
        """:math:`G(i\\omega) = C(i\\omega I - A)^{-1}B + D`, shape (len(omega), outputs, inputs)."""
        return frequency_response(self, omega)

    def to_scipy(self):
        """The model as :class:`scipy.signal.StateSpace` (scipy keeps no names: they are this object's)."""
        import scipy.signal

        return scipy.signal.StateSpace(self.A, self.B, self.C, self.D)

    def to_control(self):
        """The model as :class:`control.StateSpace`, with the state, input and output names.

        python-control is an optional extra: ``pip install 'samtb[control]'``.
        """
        try:
            import control
        except ImportError:
            raise ImportError("to_control() needs the python-control package: pip install 'samtb[control]'") from None
        return control.ss(self.A, self.B, self.C, self.D, states=list(self.state_names),
                          inputs=list(self.input_names), outputs=list(self.output_names), name=self.name)

    def arrays(self) -> dict:
        """Everything as numpy arrays (names and units as string arrays): the contents of :meth:`save`."""
        return dict(A=self.A, B=self.B, C=self.C, D=self.D,
                    state_names=np.array(self.state_names), state_units=np.array(self.state_units),
                    input_names=np.array(self.input_names), input_units=np.array(self.input_units),
                    output_names=np.array(self.output_names), output_units=np.array(self.output_units),
                    reference_state=self.reference_state, output_reference=self.output_reference,
                    speed=np.array(self.speed), about=np.array(self.about),
                    modes=np.array(-1 if self.modes is None else self.modes),
                    natural_frequencies=self.natural_frequencies, name=np.array(self.name))

    def save(self, path):
        """Write the model to ``path`` (.npz, atomically), with names and units; read it with :func:`load_npz`."""
        data = self.arrays()

        def write(tmp):
            with open(tmp, "wb") as fh:
                np.savez(fh, **data)

        return atomic_write(path, write)


def load_npz(path) -> StateSpaceModel:
    """Read a model written by :meth:`StateSpaceModel.save`."""
    with np.load(path, allow_pickle=False) as z:
        names = lambda k: tuple(str(s) for s in z[k])  # noqa: E731
        modes = int(z["modes"])
        return StateSpaceModel(A=z["A"], B=z["B"], C=z["C"], D=z["D"], state_names=names("state_names"),
                               state_units=names("state_units"), input_names=names("input_names"),
                               input_units=names("input_units"), output_names=names("output_names"),
                               output_units=names("output_units"), reference_state=z["reference_state"],
                               output_reference=z["output_reference"], speed=float(z["speed"]),
                               about=str(z["about"]), modes=None if modes < 0 else modes,
                               natural_frequencies=z["natural_frequencies"], name=str(z["name"]))


@dataclass(frozen=True, eq=False)
class SecondOrder:
    r"""The linearised second-order system :math:`M\ddot x + D\dot x + Kx = B_u u`, hub first (module docstring)."""

    mass: np.ndarray
    damping: np.ndarray        # G + C
    stiffness: np.ndarray
    inputs: np.ndarray         # (n+1, n_inputs)
    position_outputs: np.ndarray  # (n_out_pos, n+1): theta, v_tip, root moment rows act on x
    q_ref: np.ndarray
    speed: float


def second_order(model: Model, about: str = "rest", speed: float = 0.0, tip_force: bool = False) -> SecondOrder:
    """The matrices of the module docstring at the reference (``about``, ``speed`` [rad/s])."""
    speed = float(speed)
    lin = _coupled_linearise(model, speed, reference="steady" if about == "steady" else "undeformed")
    q = lin.q_ref
    n = model.n
    zero = np.zeros(n)
    kin = model.kinematics(q, zero)
    mass, _ = model.mass_and_bias(q, zero, speed, kin)
    m = model.node_mass.size
    x, y = kin.x[:m], kin.y[:m]
    mw = model.node_mass
    nt = model.n_translational
    c = np.zeros(n)
    c[:nt] = (mw * x) @ kin.jx + (mw * y) @ kin.jy
    g = np.zeros((n + 1, n + 1))
    g[0, 1:] = 2.0 * speed * c
    g[1:, 0] = -2.0 * speed * c
    g[1:, 1:] = lin.gyroscopic
    if lin.damped:
        g[1:, 1:] += lin.damping
    k = np.zeros((n + 1, n + 1))
    k[1:, 1:] = lin.stiffness
    tip = model.tip_jacobian(q)
    b = np.zeros((n + 1, 2 if tip_force else 1))
    b[0, 0] = 1.0
    if tip_force:
        b[0, 1] = kin.x[-1]          # moment of the tip force about the hub axis [m]
        b[1:, 1] = tip[1]
    ei0 = float(model.beam.properties(np.zeros(1)).bending_stiffness[0])
    out = np.zeros((3, n + 1))
    out[0, 0] = 1.0
    out[1, 1:] = tip[1]
    out[2, 1:] = ei0 * np.asarray(model.psi_slope_root)
    return SecondOrder(mass=np.array(mass), damping=g, stiffness=k, inputs=b, position_outputs=out, q_ref=q,
                       speed=speed)


def _modal_basis(so: SecondOrder):
    """Mass-normalised real modes of K phi = w^2 M phi, ascending; the rigid-body mode exactly e_theta / sqrt(M_00)."""
    w2, phi = scipy.linalg.eigh(so.stiffness, so.mass)
    # the rigid-body mode is K's null vector e_theta (K's hub row and column are zero): set it exactly, and
    # M-orthogonalise the flexible ones against it (eigh returns them orthogonal already, to round-off)
    rigid = np.zeros(so.mass.shape[0])
    rigid[0] = 1.0 / np.sqrt(so.mass[0, 0])
    k0 = int(np.argmin(np.abs(w2)))
    flex = np.delete(phi, k0, axis=1)
    w2f = np.delete(w2, k0)
    order = np.argsort(w2f)
    return np.sqrt(np.clip(w2f[order], 0.0, None)), rigid, flex[:, order]


def state_space(model: Model, *, about: str = "rest", speed: float | None = None, modes: int | None = None,
                tip_force: bool = False, name: str = "samtb") -> StateSpaceModel:
    """The linear model of the free hub and beam of ``model`` (module docstring).

    ``about`` "rest" (speed must be 0 or None) or "steady" (at ``speed`` [rad/s] >= 0); ``modes`` the number
    of flexible modes kept (None: all, in the model's own coordinates); ``tip_force`` adds the second input.
    Errors name the argument (``about``, ``speed``, ``modes``).
    """
    if about not in ABOUT:
        raise CaseError("about", about, f"must be one of {ABOUT}")
    if speed is None:
        speed = 0.0
    if isinstance(speed, bool) or not (isinstance(speed, Real) and np.isfinite(speed) and speed >= 0):
        raise CaseError("speed", speed, "must be a finite hub speed >= 0 [rad/s]")
    if about == "rest" and speed != 0:
        raise CaseError("speed", speed, "a model about rest is at zero hub speed (use about = 'steady' for a speed)")
    n = model.n
    if modes is not None and (isinstance(modes, bool) or not isinstance(modes, Real) or int(modes) != modes
                              or not 1 <= modes <= n):
        raise CaseError("modes", modes, f"must be an integer in 1..{n} (the flexible coordinates of the model)")
    so = second_order(model, about, float(speed), tip_force)
    freqs, rigid, flex = _modal_basis(so)
    if modes is None:
        basis = None
        mass, damp, stiff, bin_, cpos = so.mass, so.damping, so.stiffness, so.inputs, so.position_outputs
        names = ["theta"] + [f"q{i + 1}" for i in range(n)]
        units = ["rad"] + [_coordinate_unit(model, i) for i in range(n)]
        rates = ["theta_dot"] + [f"q{i + 1}_dot" for i in range(n)]
        rate_units = ["rad/s"] + [u + "/s" if u != "1" else "1/s" for u in units[1:]]
    else:
        basis = np.column_stack([rigid, flex[:, : int(modes)]])
        mass = np.eye(basis.shape[1])
        damp = basis.T @ so.damping @ basis
        stiff = np.diag(np.concatenate([[0.0], freqs[: int(modes)] ** 2]))
        bin_ = basis.T @ so.inputs
        cpos = so.position_outputs @ basis
        names = ["eta_rigid"] + [f"eta{i + 1}" for i in range(int(modes))]
        units = ["kg^0.5 m"] * len(names)
        rates = [s + "_dot" for s in names]
        rate_units = ["kg^0.5 m/s"] * len(names)
    nd = mass.shape[0]
    minv = scipy.linalg.inv(mass) if basis is None else mass
    a = np.zeros((2 * nd, 2 * nd))
    a[:nd, nd:] = np.eye(nd)
    a[nd:, :nd] = -minv @ stiff
    a[nd:, nd:] = -minv @ damp
    b = np.zeros((2 * nd, bin_.shape[1]))
    b[nd:] = minv @ bin_
    c = np.zeros((4, 2 * nd))
    c[0, :nd] = cpos[0]
    c[1, nd:] = cpos[0]          # the hub rate: the rate of the hub angle
    c[2, :nd] = cpos[1]
    c[3, :nd] = cpos[2]
    d = np.zeros((4, b.shape[1]))
    ref = np.zeros(2 * (n + 1))
    ref[1 : n + 1] = so.q_ref
    ref[n + 1] = so.speed
    out_ref = np.array([0.0, so.speed, float(so.position_outputs[1, 1:] @ so.q_ref),
                        float(so.position_outputs[2, 1:] @ so.q_ref)])
    nin = b.shape[1]
    return StateSpaceModel(
        A=a, B=b, C=c, D=d, state_names=tuple(names + rates), state_units=tuple(units + rate_units),
        input_names=tuple(s for s, _ in _INPUTS[:nin]), input_units=tuple(u for _, u in _INPUTS[:nin]),
        output_names=tuple(s for s, _ in _OUTPUTS), output_units=tuple(u for _, u in _OUTPUTS),
        reference_state=ref, output_reference=out_ref, speed=so.speed, about=about,
        modes=None if modes is None else int(modes),
        natural_frequencies=np.concatenate([[0.0], freqs if modes is None else freqs[: int(modes)]]), name=name)


def _coordinate_unit(model: Model, i: int) -> str:
    """Units of the i-th flexible coordinate: slope-angle coefficients [rad], stretch and shear ones [1]."""
    return "rad" if i < model.n_alpha else "1"


def frequency_response(ss: StateSpaceModel, omega) -> np.ndarray:
    """:math:`G(i\\omega) = C(i\\omega I - A)^{-1}B + D` at the angular frequencies ``omega`` [rad/s]."""
    omega = np.atleast_1d(np.asarray(omega, float))
    eye = np.eye(ss.n_states)
    out = np.empty((omega.size, ss.C.shape[0], ss.B.shape[1]), dtype=complex)
    for i, w in enumerate(omega):
        out[i] = ss.C @ np.linalg.solve(1j * w * eye - ss.A, ss.B) + ss.D
    return out


def default_frequencies(ss: StateSpaceModel, count: int = 3, points: int = 600) -> np.ndarray:
    """A log-spaced grid [rad/s] from a tenth of the first flexible frequency to twice the ``count``-th."""
    f = ss.natural_frequencies[1:]
    f = f[f > 0]
    lo = 0.1 * f[0]
    hi = 2.0 * f[min(count, f.size) - 1]
    return np.logspace(np.log10(lo), np.log10(hi), points)
