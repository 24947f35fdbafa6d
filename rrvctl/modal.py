"""Modal analysis of the linearised coupled model.

The eigenvalues ``lambda`` of the first-order system ``x' = A x`` (``x = (q, q')``) give, per
complex pair, the natural frequency ``|lambda| / 2 pi`` and the damping ratio
``-Re(lambda) / |lambda|`` (python-control's ``damp`` convention; a real pole counts as one
mode of damping ratio 1). Each mode is labelled by the group of DOFs that holds the largest share
of its kinetic energy ``phi_g^H M_gg phi_g``: ``carbody.bounce``, ``carbody.pitch``,
``bogie1.bounce``, ``bogie1.pitch``, ``bogie2.*``, ``wheelset1.bounce`` ... and, on the elastic
track, ``track.rail``, ``track.sleeper``, ``track.ballast``.

Each mode has a ``kind``: ``"oscillatory"`` (a complex pair), ``"overdamped"`` (a real pole; its
label gets the suffix ``.overdamped``, so ``carbody.bounce`` is always an oscillating motion and
``carbody.bounce.overdamped`` a real pole whose motion is the car body's bounce) or
``"marginal"`` (on the imaginary axis to the tolerance of
:func:`rrvctl.stability.classify_stability`: the rail's undamped pinned-pinned modes).

:func:`modal_analysis` analyses the passive model; :func:`label_poles` labels the poles of any
state matrix that extends it, a closed loop from :func:`rrvctl.controllers.closed_loop` for
instance, the same way.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import ArrayLike, NDArray
from threadpoolctl import threadpool_limits

from ._validation import float_array
from .exceptions import ParameterError
from .model.coupled import CoupledModel, check_dense_size
from .stability import Stability, classify_stability, pole_classes

if TYPE_CHECKING:
    from control import StateSpace

__all__ = [
    "DENSE_SLOW_SECONDS",
    "MAX_MODAL_SECONDS",
    "MODAL_METHODS",
    "SPARSE_ABOVE",
    "VEHICLE_MODES",
    "ModalAnalysis",
    "ModalCost",
    "Mode",
    "label_poles",
    "modal_analysis",
    "modal_cost",
]

VEHICLE_MODES = (
    "carbody.bounce",
    "carbody.pitch",
    "bogie1.bounce",
    "bogie2.bounce",
    "bogie1.pitch",
    "bogie2.pitch",
    "wheelset1.bounce",
    "wheelset2.bounce",
    "wheelset3.bounce",
    "wheelset4.bounce",
)
"""The labels of the vehicle's ten modes (the rigid-track model has exactly these), in the
order of frequency of the default preset; the elastic track adds ``track.rail``,
``track.sleeper`` and ``track.ballast``."""

_VEHICLE_GROUPS = (
    ("carbody.bounce", [0]),
    ("carbody.pitch", [1]),
    ("bogie1.bounce", [2]),
    ("bogie1.pitch", [3]),
    ("bogie2.bounce", [4]),
    ("bogie2.pitch", [5]),
    ("wheelset1.bounce", [6]),
    ("wheelset2.bounce", [7]),
    ("wheelset3.bounce", [8]),
    ("wheelset4.bounce", [9]),
)


@dataclass(frozen=True)
class Mode:
    """One mode of the linear model.

    Attributes
    ----------
    label : str
        Dominant motion, e.g. ``"carbody.bounce"``.
    freq_hz : float
        Undamped natural frequency ``|lambda| / 2 pi`` [Hz].
    damping_ratio : float
        ``-Re(lambda) / |lambda|`` [-].
    eigenvalue : complex
        [rad/s]
    energy_share : dict of str to float
        Kinetic-energy fraction of each DOF group (sums to 1).
    kind : {"oscillatory", "overdamped", "marginal"}
        ``"oscillatory"``: a complex pole pair; ``"overdamped"``: a real pole (an overdamped
        motion has two, e.g. a body on a damper stiffer than critical; labelled
        ``"<body>.<motion>.overdamped"``); ``"marginal"``: a pole on the imaginary axis to the
        tolerance of :func:`rrvctl.stability.classify_stability` (an undamped rail mode).
    """

    label: str
    freq_hz: float
    damping_ratio: float
    eigenvalue: complex
    energy_share: dict[str, float]
    kind: str = "oscillatory"

    def as_dict(self) -> dict:
        """JSON-friendly ``{"label", "kind", "freq_hz", "damping_ratio"}``."""
        return {key: getattr(self, key) for key in ("label", "kind", "freq_hz", "damping_ratio")}


@dataclass(frozen=True)
class ModalAnalysis:
    """Modes sorted by frequency, with lookup by label.

    Attributes
    ----------
    modes : tuple of Mode
        The modes, sorted by natural frequency.
    n_dof : int
        DOFs of the model.
    track_kind : str
        The model's track (``"elastic"`` or ``"rigid"``).
    fmax : float or None
        None if every mode was computed; else the frequency [Hz] the modes were computed up
        to, the scope of :meth:`stability`'s verdict.
    """

    modes: tuple[Mode, ...]
    n_dof: int
    track_kind: str
    fmax: float | None = None

    def __iter__(self):
        return iter(self.modes)

    def __len__(self) -> int:
        return len(self.modes)

    def find(self, label: str) -> Mode:
        """The lowest-frequency mode with this label.

        An oscillating motion and an overdamped one of the same body carry different labels
        (``"carbody.bounce"``, ``"carbody.bounce.overdamped"``): ``find("carbody.bounce")`` is
        the oscillating mode.

        Raises
        ------
        KeyError
            If no mode carries the label.
        """
        for mode in self.modes:
            if mode.label == label:
                return mode
        raise KeyError(f"no mode labelled {label!r}")

    def sorted_for_display(self) -> tuple[Mode, ...]:
        """The oscillatory and marginal modes by frequency, then the overdamped (real) poles by
        frequency: the order of ``rrvctl modes``."""
        return tuple(sorted(self.modes, key=lambda m: (m.kind == "overdamped", m.freq_hz)))

    @property
    def max_real_part(self) -> float:
        """Largest real part of the eigenvalues [1/s], round-off included (see
        :attr:`stability` for the classification)."""
        return max(mode.eigenvalue.real for mode in self.modes)

    def stability(self, **options: Any) -> Stability:
        """Stable, marginal or unstable, with the undamped modes by label.

        Parameters
        ----------
        **options
            ``rtol``, ``atol`` of :func:`rrvctl.stability.classify_stability`.
        """
        result = classify_stability(self, **options)
        if self.fmax is None:
            return result
        return dataclasses.replace(result, fmax_hz=float(self.fmax))


_REAL_POLE_RTOL = 1e-9
"""A pole with ``Im <= 1e-9 |lambda|`` is real (a double real root computes as a pair split by
rounding)."""


def _groups(model: CoupledModel) -> list[tuple[str, NDArray[np.int64]]]:
    groups = [(label, np.array(idx)) for label, idx in _VEHICLE_GROUPS]
    if model.track is not None:
        offset = 10
        names = model.dof_names
        for label, prefix in (
            ("track.rail", "rail."),
            ("track.sleeper", "sleeper."),
            ("track.ballast", "ballast."),
        ):
            groups.append(
                (
                    label,
                    np.array([i for i in range(offset, len(names)) if names[i].startswith(prefix)]),
                )
            )
    return groups


def _label(share: dict[str, float], used: set[str]) -> str:
    """Dominant motion of a mode from its kinetic-energy shares.

    The motion kind (car-body bounce or pitch, bogie bounce or pitch, wheelset bounce, a track
    layer) is the one of largest summed share. Identical bogies (or wheelsets) move together in
    symmetric vehicles, in phase and in anti-phase, with equal shares: then the body is taken in
    order of frequency among those whose label is still free, so each body's label appears.
    """
    kinds: dict[str, list[str]] = {}
    for label in share:
        body, motion = label.split(".")
        kind = f"{body.rstrip('1234')}.{motion}"
        kinds.setdefault(kind, []).append(label)
    kind = max(kinds, key=lambda k: sum(share[label] for label in kinds[k]))
    members = sorted(kinds[kind], key=lambda label: -share[label])
    best = members[0]
    if len(members) == 1:
        return best
    close = [label for label in members if share[label] >= 0.67 * share[best]]
    if len(close) == 1:
        return best
    free = [label for label in sorted(close) if label not in used]
    return free[0] if free else best


def _state_matrix(model: CoupledModel, system: object) -> NDArray[np.float64]:
    """The square state matrix of ``system`` (a StateSpace or an array), checked against
    ``model``."""
    a = getattr(system, "A", system)
    a = float_array(
        a,
        "`system` must be a StateSpace or a square state matrix; got {kind}",
        kind=type(system).__name__,
    )
    n = model.n_dof
    if a.ndim != 2 or a.shape[0] != a.shape[1] or a.shape[0] < 2 * n:
        raise ParameterError(
            f"`system` must have a square state matrix of at least 2 n_dof = {2 * n} states, "
            f"the first 2 n_dof being (q, q') of the model; got shape {a.shape}"
        )
    if not np.all(np.isfinite(a)):
        raise ParameterError("`system` state matrix must be finite; got a NaN or inf")
    return a


def _energy_shares(model: CoupledModel, phi: NDArray) -> list[dict[str, float]]:
    """Kinetic-energy share of each DOF group, ``phi_g^H M_gg phi_g / sum``, for the columns
    of ``phi`` (n_dof, n_modes)."""
    mass = sp.csr_array(model.mass)
    energies = []
    labels = []
    for label, idx in _groups(model):
        labels.append(label)
        if idx.size == 0:
            energies.append(np.zeros(phi.shape[1]))
            continue
        block = mass[idx][:, idx]
        part = phi[idx]
        energies.append(np.real(np.sum(np.conj(part) * (block @ part), axis=0)))
    table = np.array(energies)  # (n_groups, n_modes)
    totals = table.sum(axis=0)
    totals[totals == 0.0] = 1.0
    table = table / totals
    return [
        {label: float(table[g, j]) for g, label in enumerate(labels)} for j in range(table.shape[1])
    ]


def _modes(
    model: CoupledModel,
    eigenvalues: NDArray[np.complex128],
    vectors: NDArray[np.complex128],
    *,
    fmax: float | None = None,
) -> ModalAnalysis:
    """Label each eigenvalue (upper half plane; up to ``fmax`` [Hz] if given) by the kinetic
    energy of the first ``n_dof`` components of its eigenvector, in order of ``|lambda|``."""
    n = model.n_dof
    keep = eigenvalues.imag >= 0.0
    if fmax is not None:
        keep &= np.abs(eigenvalues) <= 2 * np.pi * fmax
    shares = _energy_shares(model, vectors[:n, keep])
    return _labelled(model, eigenvalues[keep], shares)


def _labelled(
    model: CoupledModel, eigenvalues: NDArray[np.complex128], shares: list[dict[str, float]]
) -> ModalAnalysis:
    raw = sorted(
        zip((complex(lam) for lam in eigenvalues), shares, strict=True), key=lambda i: abs(i[0])
    )
    classes = pole_classes([lam for lam, _ in raw])  # the tolerance of classify_stability
    used: dict[bool, set[str]] = {True: set(), False: set()}
    modes = []
    for (lam, share), cls in zip(raw, classes, strict=True):
        magnitude = abs(lam)
        oscillatory = lam.imag > _REAL_POLE_RTOL * magnitude
        kind = "marginal" if cls == "marginal" else "oscillatory" if oscillatory else "overdamped"
        family = kind != "overdamped"
        label = _label(share, used[family])
        used[family].add(label)
        modes.append(
            Mode(
                label=label if family else f"{label}.overdamped",
                freq_hz=float(magnitude / (2 * np.pi)),
                damping_ratio=float(-lam.real / magnitude) if magnitude > 0 else 1.0,
                eigenvalue=lam,
                energy_share=share,
                kind=kind,
            )
        )
    return ModalAnalysis(tuple(modes), model.n_dof, model.track_kind)


MODAL_METHODS = ("auto", "dense", "sparse")

SPARSE_ABOVE = 2000
"""Models above this many DOFs take the sparse solver when ``fmax`` is given (``method="auto"``):
the dense one's time grows as ``n^3`` (a minute at some 3000 DOF), the sparse one's as ``n``."""

SLICE_MODES = 30
"""Eigenpairs asked of each shift-invert Lanczos run of the sparse solver: 30 ran the modes
below 120 Hz of 1000 sleepers (686) in 5-8 s against 12 s with 60 and 14 s with 120 (ARPACK's
orthogonalisation grows as the square of the Lanczos basis, twice the pairs asked)."""


DENSE_SECONDS_PER_STATE3 = 1.5e-9
"""Time of the dense eigen-analysis per cubed state count [s / (2 n_dof)^3], single-threaded
LAPACK ``geev`` with eigenvectors, measured on one x86-64 core (2020s): 0.19 s for 254 DOF,
2.0 s for 614 DOF, rounded up. An estimate, good to a factor of about two across machines."""

SPARSE_SECONDS_PER_DOF_MODE = 3e-6
"""Time of the sparse analysis per DOF and per mode found [s]: each shift-invert Lanczos run
yields :data:`SLICE_MODES` modes at a cost proportional to the DOFs times the modes, so the
whole costs ``n_dof x n_modes``; measured 3.6e-6 (614 DOF, 149 modes), 2.5e-6 (1514 DOF, 362
modes), 2.4e-6 (3014 DOF, 717 modes) on one x86-64 core, rounded up."""

SPARSE_BYTES_PER_DOF_MODE = 32
"""Memory of the sparse analysis per DOF and per mode found [bytes]: the eigenvectors (8),
their products with ``M`` and ``C`` and the energy shares (about three times more)."""

_BASE_BYTES = 120 * 2**20
"""Memory of the interpreter with numpy and scipy loaded and a model assembled [bytes]."""

DENSE_SLOW_SECONDS = 30.0
"""The dense analysis is "slow" beyond this estimate [s]: the default then computes the modes
below :data:`DEFAULT_SPARSE_FMAX` by the sparse path instead."""

DEFAULT_SPARSE_FMAX = 120.0
"""Top of the modes [Hz] the default computes when the dense analysis would be slow or big:
the frequencies ``rrvctl modes`` lists (vehicle modes and the track's first band)."""

MAX_MODAL_SECONDS = 600.0
"""Longest estimated modal analysis run without being asked to [s]: ten minutes."""

_MAX_SPARSE_SHARE = 0.5
"""Largest share of the spectrum the sparse path computes: beyond half the modes, a few dozen
at a time by shift-invert cost more than the dense analysis of all of them."""


@dataclass(frozen=True)
class ModalCost:
    """Estimate of a modal analysis before it runs (see :func:`modal_cost`).

    Attributes
    ----------
    method : {"dense", "sparse"}
        The path it estimates.
    fmax : float or None
        Top of the modes computed [Hz]; None: every mode.
    n_dof : int
        DOFs of the model.
    n_modes : int
        Modes the analysis computes (an estimate on the sparse path) [-].
    seconds : float
        Estimated time [s] (one core).
    memory_bytes : float
        Estimated peak memory [bytes].
    refusal : str or None
        Why this analysis is refused unless forced (the estimate beyond a limit), or None.
    """

    method: str
    fmax: float | None
    n_dof: int
    n_modes: int
    seconds: float
    memory_bytes: float
    refusal: str | None

    @property
    def over_memory(self) -> bool:
        """Whether the analysis' own arrays (the estimate less the interpreter's base) exceed
        the memory limit (:func:`rrvctl.limits.memory_limit_bytes`)."""
        from .limits import memory_limit_bytes

        return self.memory_bytes - _BASE_BYTES > memory_limit_bytes()

    def describe(self) -> str:
        """One phrase, e.g. ``"the sparse analysis of the 700 modes below 200 Hz of 3014 DOF:
        about 6 s and 200 MiB"``."""
        what = (
            f"the dense analysis of all {2 * self.n_dof} states of {self.n_dof} DOF"
            if self.method == "dense"
            else f"the sparse analysis of the ~{self.n_modes} modes below {self.fmax:g} Hz of "
            f"{self.n_dof} DOF"
        )
        return f"{what}: about {_duration(self.seconds)} and {_bytes(self.memory_bytes)}"


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.2g} s"
    if seconds < 7200:
        return f"{seconds / 60:.3g} min"
    return f"{seconds / 3600:.3g} h"


def _bytes(n: float) -> str:
    for unit, scale in (("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20)):
        if n >= scale:
            return f"{n / scale:.3g} {unit}"
    return f"{n / 2**10:.3g} KiB"


def _modes_per_sleeper(params: Any, fmax: float, track: str) -> tuple[float, float]:
    """Undamped modes below ``fmax`` of a model: ``(count at 0 sleepers, per sleeper)`` from
    the exact counts of two short tracks of the same make-up (the count grows linearly with the
    track length, as the DOFs do)."""
    from .model import build_model

    top = (2 * np.pi * fmax) ** 2
    counts = []
    sizes = (16, 32) if track == "elastic" else (0,)
    for n in sizes:
        short = (
            dataclasses.replace(params, track=dataclasses.replace(params.track, n_sleepers=n))
            if n
            else params
        )
        model = build_model(short, track=track)
        with threadpool_limits(1):
            omega2 = sla.eigh(
                model.linear_stiffness.toarray(), model.mass.toarray(), eigvals_only=True
            )
        counts.append(int(np.count_nonzero(omega2 <= top)))
    if track != "elastic":
        return float(counts[0]), 0.0
    per = (counts[1] - counts[0]) / (sizes[1] - sizes[0])
    return counts[0] - per * sizes[0], per


def modal_cost(
    params: Any,
    *,
    fmax: float | None = None,
    method: str = "auto",
    track: str = "elastic",
) -> ModalCost:
    """Estimate the time and memory of :func:`modal_analysis` before building the model.

    Parameters
    ----------
    params : rrvctl.parameters.Parameters
    fmax : float, optional
        Top of the modes [Hz]; None: every mode.
    method : {"auto", "dense", "sparse"}
        ``"auto"``: with ``fmax``, sparse above :data:`SPARSE_ABOVE` DOFs or where the dense
        analysis is estimated slower than :data:`DENSE_SLOW_SECONDS`, else dense; without
        ``fmax``, dense (see the CLI for the switch to the sparse path).
    track : {"elastic", "rigid"}

    Returns
    -------
    ModalCost

    Notes
    -----
    Dense: ``t = c_d (2 n)^3`` with ``c_d`` = :data:`DENSE_SECONDS_PER_STATE3` and the memory
    of :func:`rrvctl.limits.dense_bytes`. Sparse: ``t = c_s n N`` with ``N`` the modes below
    ``fmax`` (counted exactly on two short tracks and extrapolated per sleeper) and ``c_s`` =
    :data:`SPARSE_SECONDS_PER_DOF_MODE`; memory ``b_s n N`` (:data:`SPARSE_BYTES_PER_DOF_MODE`);
    plus the dense damped eigenproblem of the ``N`` projected modes, ``c_d (2 N)^3`` and the
    memory of ``dense_bytes(N)`` and of the complex mode shapes, ``16 n N``.
    Refused (``refusal`` set) beyond :data:`MAX_MODAL_SECONDS`, beyond the memory limit
    (:func:`rrvctl.limits.memory_limit_bytes`) or, sparse, for more than half the spectrum.
    """
    from .limits import dense_bytes, memory_limit_bytes, model_dofs

    if method not in MODAL_METHODS:
        raise ParameterError(f"`method` must be one of {', '.join(MODAL_METHODS)}; got {method!r}")
    n_dof = model_dofs(params, track=track)
    dense_seconds = DENSE_SECONDS_PER_STATE3 * (2.0 * n_dof) ** 3
    if method == "auto":
        slow = n_dof > SPARSE_ABOVE or dense_seconds > DENSE_SLOW_SECONDS
        method = "sparse" if fmax is not None and slow else "dense"
    if method == "sparse" and fmax is None:
        raise ParameterError("the sparse modal analysis needs `fmax` [Hz]")
    limit = memory_limit_bytes()
    if method == "dense":
        seconds, memory, n_modes = dense_seconds, _BASE_BYTES + dense_bytes(n_dof), 2 * n_dof
        over = None
    else:
        base, per = _modes_per_sleeper(params, float(fmax), track)
        sleepers = params.track.n_sleepers if track == "elastic" else 0
        n_modes = int(min(n_dof, max(0.0, round(base + per * sleepers))))
        # the Lanczos slices, then the dense damped eigenproblem of the N projected modes
        seconds = SPARSE_SECONDS_PER_DOF_MODE * n_dof * max(n_modes, 1)
        seconds += DENSE_SECONDS_PER_STATE3 * (2.0 * n_modes) ** 3
        memory = _BASE_BYTES + SPARSE_BYTES_PER_DOF_MODE * n_dof * max(n_modes, 1)
        memory += dense_bytes(n_modes) + 16 * n_dof * n_modes  # and the complex mode shapes
        over = (
            f"the ~{n_modes} modes below {fmax:g} Hz are more than half of the model's "
            f"{n_dof}: the dense analysis (no `fmax`) is the one for them"
            if n_modes > _MAX_SPARSE_SHARE * n_dof
            else None
        )
    cost = ModalCost(method, fmax, n_dof, n_modes, seconds, memory, None)
    beyond = []
    if seconds > MAX_MODAL_SECONDS:
        beyond.append(f"the {_duration(MAX_MODAL_SECONDS)} limit")
    if memory - _BASE_BYTES > limit:  # the analysis' own arrays against the limit
        beyond.append(f"the {_bytes(limit)} memory limit (RRVCTL_MEMORY_LIMIT in GiB sets it)")
    reasons = ([over] if over else []) + ([f"more than {' and '.join(beyond)}"] if beyond else [])
    if not reasons:
        return cost
    return dataclasses.replace(cost, refusal=f"{cost.describe()}; {'; '.join(reasons)}")


def _dense(model: CoupledModel, fmax: float | None) -> ModalAnalysis:
    check_dense_size(model.n_dof, "the dense modal analysis")
    n = model.n_dof
    mass = sp.csc_array(model.mass)
    lu = spla.splu(mass)
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -lu.solve(model.linear_stiffness.toarray())
    a[n:, n:] = -lu.solve(model.damping.toarray())
    # single-threaded LAPACK: on a busy machine threads contend (80x slower on 2 shared cores,
    # measured), and the eigenvalues do not depend on the thread count
    with threadpool_limits(1):
        eigenvalues, vectors = sla.eig(a)
    return _modes(model, eigenvalues, vectors, fmax=fmax)


def _undamped_slices(
    stiffness: sp.csc_array, mass: sp.csc_array, top: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Every eigenpair of ``K phi = omega^2 M phi`` with ``omega^2 <= top``, by shift-invert
    Lanczos runs (ARPACK) at shifts ``sigma`` moving up the spectrum.

    A run returns the :data:`SLICE_MODES` eigenvalues nearest its shift, so every eigenvalue
    within ``r`` (the farthest one returned) of ``sigma`` is among them: the run covers
    ``[sigma - r, sigma + r]``. The next shift goes one radius beyond the covered range; if its
    range leaves a gap below (the spectrum got denser), the shift moves back half-way.
    """
    n = stiffness.shape[0]
    k = min(SLICE_MODES, n - 2)
    values: list[NDArray[np.float64]] = []
    vectors: list[NDArray[np.float64]] = []
    covered = 0.0  # every eigenvalue below this is found (K is positive definite)
    sigma = 0.0
    for _ in range(100_000):
        w, v = spla.eigsh(stiffness, k=k, M=mass, sigma=sigma, which="LM", tol=1e-10)
        r = float(np.max(np.abs(w - sigma)))
        if sigma - r > covered:  # a gap below the range: shift back half-way
            sigma = 0.5 * (covered + sigma)
            continue
        new = (w > covered * (1.0 + 1e-10)) & (w <= sigma + r)
        values.append(w[new])
        vectors.append(v[:, new])
        covered = sigma + r
        if covered >= top or w.size < k:
            break
        sigma = covered + r  # the next range starts about where this one ends
    lam = np.concatenate(values)
    phi = np.concatenate(vectors, axis=1)
    keep = lam <= top
    return lam[keep], phi[:, keep]


def _sparse(model: CoupledModel, fmax: float) -> ModalAnalysis:
    """Modes below ``fmax``: the model projected on its undamped modes below ``fmax`` (shift-
    invert Lanczos), then the damped eigenproblem of the projection, its damping in full."""
    stiffness = sp.csc_array(model.linear_stiffness)
    mass = sp.csc_array(model.mass)
    with threadpool_limits(1):  # BLAS-2 on ARPACK's vectors: threads only contend
        _, phi = _undamped_slices(stiffness, mass, (2 * np.pi * fmax) ** 2)
        # q = phi r: M_r r'' + C_r r' + K_r r = 0, C_r = phi^T C phi with its off-diagonal
        # terms (the dampers couple the modes: the modal, diagonal C_r is wrong by a third in
        # the car-body bounce of a coach with heavy secondary damping)
        n_r = phi.shape[1]
        m_r = phi.T @ (mass @ phi)
        a = np.zeros((2 * n_r, 2 * n_r))
        a[:n_r, n_r:] = np.eye(n_r)
        a[n_r:, :n_r] = -np.linalg.solve(m_r, phi.T @ (stiffness @ phi))
        a[n_r:, n_r:] = -np.linalg.solve(m_r, phi.T @ (sp.csr_array(model.damping) @ phi))
        eigenvalues, vectors = sla.eig(a, overwrite_a=True, check_finite=False)
    keep = (eigenvalues.imag >= 0.0) & (np.abs(eigenvalues) <= 2 * np.pi * fmax)  # as _modes
    return _modes(model, eigenvalues[keep], phi @ vectors[:n_r, keep], fmax=fmax)


def modal_analysis(
    model: CoupledModel, *, fmax: float | None = None, method: str = "auto"
) -> ModalAnalysis:
    """Natural frequencies, damping ratios and labels of the modes of the linearised model.

    Parameters
    ----------
    model : CoupledModel
    fmax : float, optional
        Only the modes with ``|lambda| / 2 pi <= fmax`` [Hz]; None: every mode (dense only).
    method : {"auto", "dense", "sparse"}
        ``"dense"``: every eigenvalue of the ``2 n`` first-order state matrix (LAPACK), exact
        with the damping as it is; up to :data:`MAX_DENSE_DOF` DOFs. ``"sparse"`` (needs
        ``fmax``): the undamped modes ``phi`` below ``fmax`` by shift-invert Lanczos on the
        sparse ``K``, ``M``, in slices (:func:`_undamped_slices`), then every eigenvalue of
        the model projected on them, ``q = phi r``, with the projected damping
        ``phi^T C phi`` in full (the dampers couple the modes); the slices' memory and time
        grow with the track length times the number of modes, the projected problem's with
        the cube of the number of modes. ``"auto"``: dense up to :data:`SPARSE_ABOVE` DOFs or
        without ``fmax``, sparse above.

    Returns
    -------
    ModalAnalysis
        One entry per complex-conjugate pair (positive imaginary part) and per real pole,
        sorted by natural frequency.

    Raises
    ------
    ParameterError
        ``method`` unknown, ``fmax`` not > 0, the dense method on a model too large for the
        memory limit (refused before anything is allocated), or the sparse method without
        ``fmax``.

    Notes
    -----
    The sparse method leaves out the modes above ``fmax`` (a Ritz approximation: the
    frequencies near ``fmax`` a little low, by the static flexibility of the modes left
    out), but not the coupling of the kept modes through the damping: on a 60-sleeper track
    the vehicle modes of every preset agree with the dense method within 0.5 % in frequency
    and 0.002 in damping ratio, the overdamped ones included. The modal (diagonal) damping
    ``zeta = phi^T C phi / (2 omega)`` that it replaced is exact only for damping
    proportional to the modes: it put the car-body bounce of the Zhai coach, whose secondary
    dampers couple car body and bogies strongly, at 1.06 Hz against the exact 1.62 Hz.

    See Also
    --------
    label_poles : the same for a closed loop (or any state matrix extending the model's).
    """
    if method not in MODAL_METHODS:
        raise ParameterError(f"`method` must be one of {', '.join(MODAL_METHODS)}; got {method!r}")
    if fmax is not None and not (np.isfinite(fmax) and fmax > 0):
        raise ParameterError(f"`fmax` must be a finite frequency > 0 [Hz]; got {fmax!r}")
    if method == "auto":
        method = "dense" if model.n_dof <= SPARSE_ABOVE or fmax is None else "sparse"
    if method == "sparse":
        if fmax is None:
            raise ParameterError("the sparse modal analysis needs `fmax` [Hz]")
        analysis = _sparse(model, float(fmax))
    else:
        analysis = _dense(model, fmax)
    if fmax is None:
        return analysis
    return dataclasses.replace(analysis, fmax=float(fmax))  # the verdict's scope


def label_poles(model: CoupledModel, system: StateSpace | ArrayLike) -> ModalAnalysis:
    """Poles of a state-space system built on ``model``, labelled as :func:`modal_analysis`
    labels the modes.

    Each pole (one per complex pair, and every real pole) is labelled by the DOF group holding
    most of the kinetic energy ``phi_g^H M_gg phi_g`` of its eigenvector restricted to the
    model's ``n_dof`` displacements (the first ``n_dof`` states); the states beyond ``2 n_dof``
    (a controller's integrators and filters, an actuator lag) carry no kinetic energy and do not
    enter the label.

    Parameters
    ----------
    model : CoupledModel
        The model whose DOFs the first states are.
    system : control.StateSpace or array_like, shape (n_states, n_states)
        A system whose first ``2 n_dof`` states are ``(q, q')`` of ``model`` in the order of
        :attr:`~rrvctl.model.coupled.CoupledModel.dof_names` [m, rad, m/s, rad/s], as
        :func:`rrvctl.linear.linearize` builds them and
        :func:`rrvctl.controllers.closed_loop` keeps them; or its state matrix ``A`` [1/s].
        ``n_states >= 2 n_dof``.

    Returns
    -------
    ModalAnalysis
        One entry per pole in the closed upper half plane, sorted by ``|lambda|``:
        ``eigenvalue`` [rad/s], ``freq_hz = |lambda| / 2 pi`` [Hz], ``damping_ratio``
        ``-Re(lambda) / |lambda|`` [-] (negative for an unstable pole), ``label`` and
        ``energy_share``. The open-loop system ``linearize(model)`` gives the modes of
        :func:`modal_analysis`.

    Raises
    ------
    ParameterError
        ``system`` is not square, has fewer than ``2 n_dof`` states or is not finite.

    Notes
    -----
    The eigen-decomposition runs with single-threaded BLAS, so the poles do not depend on the
    machine's thread count (multithreaded LAPACK changes their last bits). Where the loop
    moves a body's motion into another mode, the label follows the energy: a car body held by
    a stiff loop may leave no pole labelled ``carbody.bounce``, only real poles or bogie modes
    carrying it.
    """
    a = _state_matrix(model, system)
    with threadpool_limits(1):
        eigenvalues, vectors = sla.eig(a)
    return _modes(model, eigenvalues, vectors)
