"""The secondary actuators as a linear system: command -> force, for the front and rear pair.

Owns the servo as a linear system (command to force) built from
:class:`~rrvctl.parameters.ActuatorParameters`. Must not: sample it, close a loop or apply a
nonlinearity (the sampled plant is :mod:`rrvctl.digital`, saturation and bump stops the
simulator's, :mod:`rrvctl.simulate`). Neighbours: the parameters in :mod:`rrvctl.parameters`,
the sampled plant in :mod:`rrvctl.digital`, the sensors in :mod:`rrvctl.sensors`.

:class:`~rrvctl.parameters.ActuatorParameters` (the ``[actuator]`` table of a preset, also
``params.actuator``) gives the servo's order, bandwidth and damping, the force and stroke
limits and the controller's sample time and computation delay. :func:`actuator_system` is the
continuous servo of both actuators; :func:`rrvctl.digital.sampled_plant` puts it in series
with the vehicle-track plant and samples the two together exactly.

Saturation (``force_limit``) and the bump stop (``stroke_limit``, ``bump_stop_stiffness``) are
nonlinear: the simulator applies them; the linear paths (sampled loop, margins, comfort) check
the force and stroke they produce against the limits instead.
"""

from __future__ import annotations

import control as ct
import numpy as np
from numpy.typing import NDArray

from .parameters import ACTUATOR_ORDERS, ActuatorParameters

__all__ = [
    "ACTUATOR_ORDERS",
    "IDEAL_ACTUATOR",
    "ActuatorParameters",
    "actuator_matrices",
    "actuator_system",
    "order_words",
]

IDEAL_ACTUATOR = ActuatorParameters(order=0, computation_delay_samples=0)
"""The paper's assumption: the force equals the command at once, no computation delay (a
1 kHz controller). Not a part anyone can build: use it only for the paper's formulation."""


_ORDER_WORDS = {0: "zero", 1: "first", 2: "second"}


def order_words(order: int) -> str:
    """An actuator's order in words for reports and messages: ``"second-order"``."""
    return f"{_ORDER_WORDS.get(order, order)}-order"


def actuator_matrices(
    actuator: ActuatorParameters,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Continuous ``(A, B, C, D)`` of ONE actuator, command [N] -> force [N].

    Order 0: ``D = 1`` (no state); order 1: ``f' = (u - f) / tau``; order 2: states
    ``(f, f')`` with ``f'' = omega^2 (u - f) - 2 zeta omega f'``.
    """
    omega = 2.0 * np.pi * actuator.bandwidth_hz
    if actuator.order == 0:
        return np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.ones((1, 1))
    if actuator.order == 1:
        return (
            np.array([[-omega]]),
            np.array([[omega]]),
            np.array([[1.0]]),
            np.zeros((1, 1)),
        )
    zeta = actuator.damping_ratio
    return (
        np.array([[0.0, 1.0], [-(omega**2), -2.0 * zeta * omega]]),
        np.array([[0.0], [omega**2]]),
        np.array([[1.0, 0.0]]),
        np.zeros((1, 1)),
    )


def actuator_system(actuator: ActuatorParameters, *, name: str = "actuator") -> ct.StateSpace:
    """Continuous servo of the front and rear actuators as a python-control ``StateSpace``.

    Inputs ``actuator_front_command``, ``actuator_rear_command``, outputs ``actuator_front``,
    ``actuator_rear`` [N] (python-control spelling of ``actuator.front`` ...); states
    ``actuator_front_force`` (and ``..._rate`` for order 2) per actuator.
    """
    a, b, c, d = actuator_matrices(actuator)
    n = a.shape[0]
    suffix = ["force", "rate"][:n]
    states = [f"actuator_{side}_{s}" for side in ("front", "rear") for s in suffix]
    return ct.ss(
        np.kron(np.eye(2), a),
        np.kron(np.eye(2), b),
        np.kron(np.eye(2), c),
        np.kron(np.eye(2), d),
        inputs=["actuator_front_command", "actuator_rear_command"],
        outputs=["actuator_front", "actuator_rear"],
        states=states,
        name=name,
    )
