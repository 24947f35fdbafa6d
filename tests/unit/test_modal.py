"""Modal analysis: stability, labels and the ranges published for such vehicles."""

import numpy as np
import pytest

from rrvctl.controllers import PAPER_GAINS, PIDSuspension, closed_loop
from rrvctl.exceptions import ParameterError
from rrvctl.linear import linearize
from rrvctl.modal import VEHICLE_MODES, label_poles, modal_analysis
from rrvctl.model import build_model
from rrvctl.presets import load_preset

from ..conftest import VEHICLE_PRESETS

# Ranges for conventional bogie vehicles: car-body bounce and pitch 0.8-2 Hz (comfort design;
# Iwnicki, Handbook of Railway Vehicle Dynamics, ch. 9, about 1 Hz); bogie bounce and pitch
# 4-15 Hz; wheelset on the track (P2) 30-100 Hz (Knothe & Grassie, Vehicle System Dynamics
# 22 (1993)).
RANGES = {
    "carbody.bounce": (0.7, 2.0),
    "carbody.pitch": (0.7, 2.0),
    "bogie1.bounce": (4.0, 15.0),
    "bogie2.bounce": (4.0, 15.0),
    "bogie1.pitch": (4.0, 15.0),
    "bogie2.pitch": (4.0, 15.0),
    "wheelset1.bounce": (30.0, 100.0),
}


@pytest.fixture(scope="module", params=VEHICLE_PRESETS)
def analysis(request):
    return modal_analysis(build_model(load_preset(request.param)))


def test_all_modes_stable(analysis):
    """No pole in the right half plane, and the classification says so.

    The rail's pinned-pinned modes have a node at every sleeper, so the pads cannot damp them
    and the rail itself has no damping (as in the paper): they sit on the imaginary axis
    (damping ratio 0 to round-off, of either sign): kind ``marginal``, and the model is
    marginal, never unstable. Every other mode is damped.
    """
    n_poles = sum(1 if m.eigenvalue.imag == 0 else 2 for m in analysis)
    assert n_poles == 2 * analysis.n_dof
    stability = analysis.stability()
    assert stability.kind == ("marginal" if analysis.track_kind == "elastic" else "stable")
    assert not stability.unstable
    undamped = [m for m in analysis if m.kind == "marginal"]
    assert len(undamped) == len(stability.marginal)
    assert all(mode.label == "track.rail" and mode.freq_hz > 1000.0 for mode in undamped)
    assert all(abs(m.damping_ratio) < 1e-8 for m in undamped)
    for mode in analysis:
        if mode.kind == "overdamped":
            assert mode.eigenvalue.imag == 0 and mode.label.endswith(".overdamped")
            assert mode.damping_ratio == 1.0
        elif mode.kind == "oscillatory":
            assert 1e-8 < mode.damping_ratio < 1.0 and not mode.label.endswith(".overdamped")
    vehicle = [m for m in analysis if not m.label.startswith("track.")]
    assert min(m.damping_ratio for m in vehicle) > 0.01


def test_each_vehicle_mode_labelled_once_in_range(analysis):
    """Each vehicle motion appears, oscillating (its own label) or overdamped (the label with
    ``.overdamped``), and every oscillating one in the published range."""
    for label in VEHICLE_MODES:
        modes = [m for m in analysis if m.label in (label, f"{label}.overdamped")]
        assert modes, label
    for label, (low, high) in RANGES.items():
        # The Zhai coach's bogie (C1 = 3e4 N s/m on 850 kg, plus C2 = 1.087e5) is overdamped
        # in bounce: no oscillating bogie-bounce mode exists to check there.
        try:
            mode = analysis.find(label)
        except KeyError:
            assert label.startswith("bogie")
            analysis.find(f"{label}.overdamped")
            continue
        assert mode.kind == "oscillatory"
        assert low <= mode.freq_hz <= high, (label, mode)


def test_oscillating_and_overdamped_car_body_modes_of_the_zhai_coach():
    """The Zhai coach's heavy secondary damping gives the car body real poles (0.84, 0.89 Hz,
    damping 1) below its oscillating bounce (1.62 Hz) and pitch (1.76 Hz): ``find`` returns the
    oscillating modes, the real poles carry ``.overdamped``, and the display order lists the
    oscillating modes first."""
    analysis = modal_analysis(build_model(load_preset("zhai2009_double_deck_coach")))
    bounce = analysis.find("carbody.bounce")
    assert bounce.kind == "oscillatory" and bounce.freq_hz == pytest.approx(1.617, abs=0.005)
    assert 0.5 < bounce.damping_ratio < 0.7
    pitch = analysis.find("carbody.pitch")
    assert pitch.kind == "oscillatory" and pitch.freq_hz == pytest.approx(1.762, abs=0.005)
    real = analysis.find("carbody.bounce.overdamped")
    assert real.kind == "overdamped" and real.freq_hz == pytest.approx(0.894, abs=0.005)
    assert real.damping_ratio == 1.0 and real.eigenvalue.imag == 0.0
    shown = analysis.sorted_for_display()
    assert shown[0] is bounce and shown[1] is pitch
    kinds = [m.kind for m in shown]
    assert kinds == sorted(kinds, key=lambda k: k == "overdamped")
    assert analysis.find("bogie1.bounce.overdamped").freq_hz > 30.0


def test_labels_of_the_default_preset(model):
    modes = modal_analysis(model)
    first = [m.label for m in modes.modes[:6]]
    assert first == list(VEHICLE_MODES[:6])  # the documented order of frequency
    assert modes.find("carbody.bounce").energy_share["carbody.bounce"] > 0.95
    track = [m for m in modes if m.label.startswith("track.")]
    assert {"track.rail", "track.sleeper", "track.ballast"} <= {m.label for m in track}
    with pytest.raises(KeyError, match=r"no mode labelled 'carbody.roll'"):
        modes.find("carbody.roll")


def test_rigid_track_has_ten_modes(rigid_model):
    modes = modal_analysis(rigid_model)
    assert len(modes) == 10
    assert sorted(m.label for m in modes) == sorted(VEHICLE_MODES)


@pytest.mark.parametrize("track", ["rigid", "elastic"])
def test_label_poles_of_the_open_loop_are_the_modal_analysis(track, rigid_model, model):
    """The poles of ``linearize(model)`` (its first states are (q, q')) get the labels,
    frequencies and damping of :func:`modal_analysis`, pole for pole."""
    model = rigid_model if track == "rigid" else model
    modes = modal_analysis(model)
    system = linearize(model)
    poles = label_poles(model, system)
    assert [p.label for p in poles] == [m.label for m in modes]
    np.testing.assert_allclose(
        [p.eigenvalue for p in poles], [m.eigenvalue for m in modes], rtol=1e-9, atol=1e-9
    )
    np.testing.assert_allclose(
        [p.damping_ratio for p in poles], [m.damping_ratio for m in modes], rtol=0, atol=1e-9
    )
    assert poles.n_dof == model.n_dof and poles.track_kind == model.track_kind
    if track == "rigid":  # the state matrix alone gives the same
        same = label_poles(model, system.A)
        assert [p.eigenvalue for p in same] == [p.eigenvalue for p in poles]


def test_label_poles_of_a_closed_loop(rigid_model):
    """Controller states (PID integrators and filters) add poles but do not enter the labels:
    every vehicle mode keeps a label, and the paper's Table 2 gains, which destabilise this
    vehicle, show as a pole of negative damping ratio."""
    plant = linearize(rigid_model, outputs=["carbody.z", "carbody.pitch"])
    paper = PIDSuspension.from_gains(PAPER_GAINS["u1"], PAPER_GAINS["u2"], sample_time=1e-3)
    loop = closed_loop(plant, paper)
    poles = label_poles(rigid_model, loop)
    n_poles = sum(1 if p.eigenvalue.imag == 0 else 2 for p in poles)
    assert n_poles == loop.nstates > 2 * rigid_model.n_dof
    assert {p.label.removesuffix(".overdamped") for p in poles} <= set(VEHICLE_MODES)
    assert poles.stability().kind == "unstable"
    assert poles.max_real_part == pytest.approx(np.max(np.linalg.eigvals(loop.A).real), rel=1e-9)
    assert poles.max_real_part > 0 and min(p.damping_ratio for p in poles) < 0
    wheelset = poles.find("wheelset1.bounce")  # far above the loop: barely moved
    assert wheelset.freq_hz == pytest.approx(
        modal_analysis(rigid_model).find("wheelset1.bounce").freq_hz, rel=0.05
    )


@pytest.mark.parametrize(
    ("system", "match"),
    [
        (np.zeros((19, 19)), r"at least 2 n_dof = 20 states.*got shape \(19, 19\)"),
        (np.zeros((20, 21)), r"square state matrix.*got shape \(20, 21\)"),
        (np.full((20, 20), np.nan), r"`system` state matrix must be finite"),
        ("A", r"`system` must be a StateSpace or a square state matrix; got str"),
    ],
)
def test_label_poles_rejects_a_bad_system(rigid_model, system, match):
    with pytest.raises(ParameterError, match=match):
        label_poles(rigid_model, system)


# --------------------------------------------------------------------------------------------
# long tracks: the sparse shift-invert solver


@pytest.fixture(scope="module")
def model_60():
    from rrvctl.parameters import replace_path

    return build_model(replace_path(load_preset(), "track.n_sleepers", 60))


def test_sparse_slices_find_every_undamped_mode_below_the_limit(model_60, monkeypatch):
    """The shift-invert Lanczos slices against LAPACK's dense ``eigh(K, M)``: the same
    eigenvalues below the limit, none missed nor repeated, with slices of 12 modes so that the
    run crosses the dense ballast band in many slices (and has to back up over gaps)."""
    import scipy.linalg as sla
    import scipy.sparse as sp

    from rrvctl import modal

    monkeypatch.setattr(modal, "SLICE_MODES", 12)
    k = sp.csc_array(model_60.linear_stiffness)
    m = sp.csc_array(model_60.mass)
    top = (2 * np.pi * 150.0) ** 2
    found, phi = modal._undamped_slices(k, m, top)
    exact = sla.eigh(k.toarray(), m.toarray(), eigvals_only=True)
    exact = exact[exact <= top]
    assert found.size == exact.size > 60
    np.testing.assert_allclose(np.sort(found), exact, rtol=1e-6)
    # the vectors are eigenvectors
    residual = k @ phi - (m @ phi) * found
    assert np.max(np.abs(residual)) < 1e-6 * np.max(np.abs(k @ phi))


@pytest.mark.parametrize("preset", VEHICLE_PRESETS)
def test_sparse_modes_agree_with_the_dense_damped_modes(preset):
    """The sparse method (the model projected on its undamped modes below 60 Hz, the damping
    projected in full) against the exact damped eigenvalues on a 60-sleeper track: the same
    modes with the same labels, the vehicle's (overdamped ones included) within 0.5 % in
    frequency and 0.002 in damping ratio (measured: 0.4 % and 0.0014 at most, the wheelsets
    and bogies). The modal damping it replaced put the Zhai coach's car-body bounce at
    1.06 Hz with damping 0.73 (exact: 1.62 Hz, 0.59): its secondary dampers couple the modes."""
    from rrvctl.parameters import replace_path

    model = build_model(replace_path(load_preset(preset), "track.n_sleepers", 60))
    dense = modal_analysis(model, fmax=60.0, method="dense")
    sparse = modal_analysis(model, fmax=60.0, method="sparse")
    assert all(m.freq_hz <= 60.0 for m in dense) and all(m.freq_hz <= 60.0 for m in sparse)
    assert [m.label for m in sparse] == [m.label for m in dense]
    vehicle = [m.label for m in dense if not m.label.startswith("track")]
    assert set(VEHICLE_MODES) <= {label.removesuffix(".overdamped") for label in vehicle}
    for label in vehicle:
        a, b = dense.find(label), sparse.find(label)
        assert b.kind == a.kind, label
        assert b.freq_hz == pytest.approx(a.freq_hz, rel=0.005), label
        assert b.damping_ratio == pytest.approx(a.damping_ratio, abs=0.002), label


@pytest.mark.parametrize("method", ["dense", "sparse"])
def test_energy_shares_are_fractions_of_the_kinetic_energy(model_60, method):
    """Each mode's shares lie in [0, 1] and add up to 1, and a complex mode shape's phase does
    not change them (``phi_g^H M_gg phi_g``: without the conjugate, ``phi^T M phi`` of a
    damped mode's complex shape turns shares negative)."""
    from rrvctl import modal

    analysis = modal_analysis(model_60, fmax=60.0, method=method)
    for mode in analysis:
        shares = np.array(list(mode.energy_share.values()))
        assert shares.min() >= -1e-12 and shares.max() <= 1.0 + 1e-12, mode.label
        assert shares.sum() == pytest.approx(1.0, abs=1e-12), mode.label
    rng = np.random.default_rng(3)
    phi = rng.standard_normal((model_60.n_dof, 4)) + 1j * rng.standard_normal((model_60.n_dof, 4))
    turned = modal._energy_shares(model_60, phi * np.exp(1j * np.pi / 3))
    for a, b in zip(modal._energy_shares(model_60, phi), turned, strict=True):
        assert b == pytest.approx(a, abs=1e-12)


def test_dense_with_fmax_is_the_subset_of_all_modes(model):
    every = modal_analysis(model)
    low = modal_analysis(model, fmax=60.0)
    assert [m.freq_hz for m in low] == [m.freq_hz for m in every if m.freq_hz <= 60.0]


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"method": "arnoldi"}, r"`method` must be one of auto, dense, sparse"),
        ({"method": "sparse"}, r"the sparse modal analysis needs `fmax`"),
        ({"fmax": -5.0}, r"`fmax` must be a finite frequency > 0"),
    ],
)
def test_modal_analysis_rejects_bad_options(rigid_model, kwargs, match):
    with pytest.raises(ParameterError, match=match):
        modal_analysis(rigid_model, **kwargs)


def test_dense_size_limit_is_checked_before_any_allocation(monkeypatch):
    from rrvctl.model.coupled import check_dense_size

    monkeypatch.setenv("RRVCTL_MEMORY_LIMIT", "1")
    check_dense_size(2000, "x")  # 40 (2 n)^2 bytes: 0.6 GiB
    with pytest.raises(ParameterError, match=r"x needs a dense .* `n_dof` = 3000 needs about"):
        check_dense_size(3000, "x")
