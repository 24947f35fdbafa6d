"""The coupled model linearised at its static equilibrium, as a python-control ``StateSpace``.

With ``q`` measured from the static equilibrium the linearised Eq. (1) of
:mod:`rrvctl.model.coupled` reads::

    M q'' + C q' + K_L q = F_eta eta + F_a u_a,   K_L = K + B^T diag(k) B,
    F_eta = -B^T diag(k)                                                     (2)

with ``k = 1 / (1 / k_H + c)`` the linearised Hertz spring in series with the rail's compliance
under the wheel (:attr:`rrvctl.model.coupled.StaticEquilibrium.effective_stiffness`), and the
state is ``x = (q, q')``. Inputs: the irregularity under each wheel
(``contact1.irregularity`` ... [m]) and the front and rear actuator forces
(``actuator.front``, ``actuator.rear`` [N]); with ``actuators="bounce_pitch"`` the latter are
replaced by the paper's ``actuator.u1`` and ``actuator.u2`` (front = u1 + u2, rear = u1 - u2).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import control as ct
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from .exceptions import ParameterError
from .model.coupled import CoupledModel, check_dense_size
from .signals import canonical_name, control_names

__all__ = [
    "ACTUATOR_INPUTS",
    "IRREGULARITY_INPUTS",
    "LinearOutputs",
    "actuator_mixer",
    "linear_outputs",
    "linearize",
]

IRREGULARITY_INPUTS = tuple(f"contact{i}.irregularity" for i in range(1, 5))
ACTUATOR_INPUTS = ("actuator.front", "actuator.rear")
BOUNCE_PITCH_INPUTS = ("actuator.u1", "actuator.u2")
MIXING = np.array([[1.0, 1.0], [1.0, -1.0]])  # (front, rear) = MIXING @ (u1, u2), Eqs. (3)-(4)


def actuator_mixer(*, name: str = "mixer") -> ct.StateSpace:
    """Static map from the paper's ``(u1, u2)`` to the ``(front, rear)`` actuator forces.

    Eqs. (3)-(4) of the paper: ``u_f = u1 + u2``, ``u_r = u1 - u2`` [N].
    """
    return ct.ss(
        [],
        [],
        [],
        MIXING,
        inputs=control_names(BOUNCE_PITCH_INPUTS),
        outputs=control_names(ACTUATOR_INPUTS),
        name=name,
    )


@dataclass(frozen=True)
class LinearOutputs:
    """Output equations ``y = C_q q + C_v q' + D_eta eta + D_a u_a`` of the linear model.

    Accelerations are written through the equations of motion, so they carry feedthrough from
    the inputs. All arrays are dense, one row per name.
    """

    names: tuple[str, ...]
    c_q: NDArray[np.float64]
    c_v: NDArray[np.float64]
    d_eta: NDArray[np.float64]
    d_act: NDArray[np.float64]


def _rows(model: CoupledModel, names: Sequence[str]) -> NDArray[np.float64]:
    out = np.zeros((len(names), model.n_dof))
    for r, name in enumerate(names):
        out[r, model.dof_index(name)] = 1.0
    return out


def linear_outputs(model: CoupledModel) -> LinearOutputs:
    """The named outputs of the linear model (see :func:`linearize`)."""
    n = model.n_dof
    body = ["carbody.z", "carbody.pitch"]
    others = ["bogie1.z", "bogie1.pitch", "bogie2.z", "bogie2.pitch"] + [
        f"wheelset{i}.z" for i in range(1, 5)
    ]
    names: list[str] = []
    c_q, c_v, d_eta, d_act = [], [], [], []

    def add(name, cq=None, cv=None, de=None, da=None):
        names.append(name)
        c_q.append(np.zeros(n) if cq is None else cq)
        c_v.append(np.zeros(n) if cv is None else cv)
        d_eta.append(np.zeros(4) if de is None else de)
        d_act.append(np.zeros(2) if da is None else da)

    sel = _rows(model, body)
    # Car-body accelerations from Eq. (2): the car body's mass is lumped, so its rows of
    # M^-1 are 1/m_c and 1/I_c on its own DOFs.
    m_inv = 1.0 / model.mass.diagonal()[:2]
    k_l = model.linear_stiffness
    for r, (label, quantity) in enumerate((("carbody", "z"), ("carbody", "pitch"))):
        add(f"{label}.{quantity}", cq=sel[r])
        add(f"{label}.vel_{quantity}", cv=sel[r])
        add(
            f"{label}.acc_{quantity}",
            cq=-m_inv[r] * k_l[[r], :].toarray().ravel(),
            cv=-m_inv[r] * model.damping[[r], :].toarray().ravel(),
            de=m_inv[r] * model.irregularity_map[r],
            da=m_inv[r] * model.actuator_map[r],
        )
    # The car body is rigid: a point at x (forward) accelerates by acc_z + x acc_pitch; above
    # the bogie centres (x = +-l1) and at the car-body ends (x = +-L/2).
    vehicle = model.params.vehicle
    i, j = names.index("carbody.acc_z"), names.index("carbody.acc_pitch")
    for suffix, x in (("", vehicle.bogie_semi_spacing), ("_end", vehicle.carbody_half_length)):
        for side, sign in (("front", 1.0), ("rear", -1.0)):
            add(
                f"carbody.acc_{side}{suffix}",
                cq=c_q[i] + sign * x * c_q[j],
                cv=c_v[i] + sign * x * c_v[j],
                de=d_eta[i] + sign * x * d_eta[j],
                da=d_act[i] + sign * x * d_act[j],
            )
    for name, row in zip(others, _rows(model, others), strict=True):
        add(name, cq=row)
    # Bogie vertical accelerations from Eq. (2) likewise: each bogie's mass is lumped on its
    # own DOF (its row of M is diagonal).
    for bogie in ("bogie1", "bogie2"):
        r = model.dof_index(f"{bogie}.z")
        m_r = model.mass.diagonal()[r]
        add(
            f"{bogie}.acc_z",
            cq=-k_l[[r], :].toarray().ravel() / m_r,
            cv=-model.damping[[r], :].toarray().ravel() / m_r,
            de=model.irregularity_map[r] / m_r,
            da=model.actuator_map[r] / m_r,
        )
    k_h = model.equilibrium.effective_stiffness
    b = model.contact_map.toarray()
    for i in range(4):
        de = np.zeros(4)
        de[i] = k_h[i]
        add(f"contact{i + 1}.force", cq=k_h[i] * b[i], de=de)
    for name, g in model.stroke_maps.items():
        add(name, cq=g)
    return LinearOutputs(
        tuple(names), np.array(c_q), np.array(c_v), np.array(d_eta), np.array(d_act)
    )


def state_names(model: CoupledModel) -> list[str]:
    """State names: the DOF names, then ``<body>.vel_<quantity>`` for their velocities."""
    velocities = []
    for name in model.dof_names:
        prefix, _, quantity = name.rpartition(".")
        velocities.append(f"{prefix}.vel_{quantity}")
    return list(model.dof_names) + velocities


def linearize(
    model: CoupledModel,
    *,
    actuators: str = "front_rear",
    outputs: Sequence[str] | None = None,
    name: str | None = None,
) -> ct.StateSpace:
    """python-control ``StateSpace`` of the model linearised at its static equilibrium.

    Parameters
    ----------
    model : CoupledModel
    actuators : {"front_rear", "bounce_pitch"}
        Actuator inputs as front and rear forces [N], or as the paper's ``u1`` (bounce) and
        ``u2`` (pitch) components (front = u1 + u2, rear = u1 - u2).
    outputs : sequence of str, optional
        Keep only these outputs (default all, see Notes).
    name : str, optional
        System name (default ``"<preset>_<track>"``; python-control forbids dots).

    Returns
    -------
    control.StateSpace
        States ``x = (q, q')`` named after the DOFs (``carbody.z``, ``rail.w[12]`` ...) and
        their velocities (``carbody.vel_z`` ...); inputs ``contact1.irregularity`` ...
        ``contact4.irregularity`` [m] and the actuator inputs [N]. python-control forbids
        dots in names, so every name appears with an underscore (``carbody_acc_z``, see
        :mod:`rrvctl.signals`).

    Notes
    -----
    Outputs: ``carbody.z`` [m], ``carbody.vel_z`` [m/s], ``carbody.acc_z`` [m/s^2], the same for
    ``pitch`` [rad, rad/s, rad/s^2]; ``carbody.acc_front``, ``carbody.acc_rear``, the car-body
    vertical acceleration above the front and rear bogie centre (``x = +-l_1``), and
    ``carbody.acc_front_end``, ``carbody.acc_rear_end`` at the car-body ends (``x = +-L/2``,
    :attr:`rrvctl.parameters.Vehicle.carbody_half_length`) [m/s^2]; ``bogie1.z``,
    ``bogie1.pitch``, ``bogie2.*``, ``wheelset1.z`` ... ``wheelset4.z``; ``bogie1.acc_z``,
    ``bogie2.acc_z`` the bogies' vertical accelerations [m/s^2]; ``contact1.force``
    ... the dynamic part of the contact forces [N], positive in compression;
    ``secondary1.stroke``, ``secondary2.stroke``, ``primary1.stroke`` ... ``primary4.stroke``
    [m], positive in extension.

    All displacements are deviations from the static equilibrium.
    """
    if actuators not in ("front_rear", "bounce_pitch"):
        raise ParameterError(
            f"`actuators` must be 'front_rear' or 'bounce_pitch'; got {actuators!r}"
        )
    n = model.n_dof
    check_dense_size(n, "the StateSpace model")
    lu = spla.splu(sp.csc_array(model.mass))
    k_l = model.linear_stiffness.toarray()
    c = model.damping.toarray()
    f_in = np.hstack([model.irregularity_map, model.actuator_map])
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -lu.solve(k_l)
    a[n:, n:] = -lu.solve(c)
    b = np.zeros((2 * n, 6))
    b[n:] = lu.solve(f_in)
    out = linear_outputs(model)
    c_ss = np.hstack([out.c_q, out.c_v])
    d_ss = np.hstack([out.d_eta, out.d_act])
    names = list(out.names)
    if outputs is not None:
        chosen = [canonical_name(o, names, what="output") for o in outputs]
        keep = [names.index(o) for o in chosen]
        c_ss, d_ss, names = c_ss[keep], d_ss[keep], chosen
    act_names = list(ACTUATOR_INPUTS)
    if actuators == "bounce_pitch":
        b[:, 4:] = b[:, 4:] @ MIXING
        d_ss[:, 4:] = d_ss[:, 4:] @ MIXING
        act_names = list(BOUNCE_PITCH_INPUTS)
    return ct.ss(
        a,
        b,
        c_ss,
        d_ss,
        states=control_names(state_names(model)),
        inputs=control_names(list(IRREGULARITY_INPUTS) + act_names),
        outputs=control_names(names),
        name=name or f"{model.params.name}_{model.track_kind}",
    )
