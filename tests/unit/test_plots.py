"""Figure helpers: axis labels from signal names, nothing dropped off an axis unannounced."""

import numpy as np
import pytest

from rrvctl.plots import (
    check_figure,
    new_figure,
    plot_frequency_magnitude,
    plot_ga_convergence,
    plot_poles,
    signal_label,
    signal_scale,
    signal_words,
)


@pytest.mark.parametrize(
    ("name", "label", "scale"),
    [
        ("carbody.acc_z", "car-body vertical acceleration [m/s$^2$]", 1.0),
        ("carbody_acc_pitch", "car-body pitch acceleration [rad/s$^2$]", 1.0),
        ("carbody.z", "car-body vertical displacement [mm]", 1e3),
        ("contact1.force", "wheel-rail force, wheel 1 [kN]", 1e-3),
        ("actuator.front", "front actuator force [kN]", 1e-3),
        ("secondary2.stroke", "secondary suspension 2 stroke [mm]", 1e3),
        ("rail.w[12]", "rail deflection at node 12 [mm]", 1e3),
    ],
)
def test_signal_labels_are_words_with_units(name, label, scale):
    assert signal_label(name) == label
    assert signal_scale(name) == scale
    assert "." not in signal_words(name) and "_" not in signal_words(name)


def test_an_unknown_signal_keeps_its_name():
    assert signal_label("foo.bar") == "foo.bar" and signal_scale("foo.bar") == 1.0


def test_ga_convergence_marks_the_means_off_its_axis():
    best = np.array([3e-5, 2e-5, 2e-5, 1.5e-5, 1.2e-5])
    mean = np.array([3.5e9, 5e8, 4e-5, 3e-5, 2e-5])  # two generations lifted by penalties
    _, axes = new_figure()
    ax = axes[0, 0]
    plot_ga_convergence(best, mean, ax=ax, unit="m + m s")
    top = ax.get_ylim()[1]
    lines = {line.get_label(): line for line in ax.get_lines()}
    inside = lines["mean"].get_ydata()
    marks = lines["mean off scale (penalised candidates)"]
    assert len(inside) + len(marks.get_xdata()) == len(mean)  # none dropped
    assert list(marks.get_xdata()) == [1, 2] and np.all(marks.get_ydata() < top)
    assert np.all(inside < top)
    assert [t.get_text() for t in ax.texts] == [
        "mean off scale at generations 1-2: 5.0e+08 to 3.5e+09"
    ]


def test_ga_convergence_notes_many_marks_once_without_overlap():
    """Six penalised generations in a row and one more: one note, no text over another."""
    best = np.full(40, 1e-5)
    mean = np.full(40, 2e-5)
    mean[[0, 1, 2, 3, 4, 5, 7]] = [3.5e9, 3e9, 1e9, 5e8, 5e8, 5e8, 1.5e9]
    fig, axes = new_figure()
    plot_ga_convergence(best, mean, ax=axes[0, 0], title="u1")
    texts = [t.get_text() for t in axes[0, 0].texts]
    assert texts == ["mean off scale at generations 1-6, 8: 5.0e+08 to 3.5e+09"]
    assert not [f for f in check_figure(fig) if f.startswith("text overlap")]


def test_ga_convergence_without_penalties_has_no_marks():
    _, axes = new_figure()
    plot_ga_convergence([2.0, 1.0], [3.0, 2.0], ax=axes[0, 0])
    assert [line.get_label() for line in axes[0, 0].get_lines()] == ["best", "mean"]


def test_poles_are_drawn_whole_and_counted_when_outside():
    poles = {"p": np.array([-900.0 + 0j, -2.0 + 50.0j, -1.0 + 0j, 0.5 + 20j])}
    _, axes = new_figure(1, 2)
    plot_poles(poles, ax=axes[0, 0], symlog=10.0)
    lo, hi = axes[0, 0].get_xlim()
    assert lo < -900.0 and hi > 0.5  # every pole inside by default
    assert axes[0, 0].get_ylim()[0] < 0.0  # real poles not cut in half
    assert not axes[0, 0].texts
    plot_poles(poles, ax=axes[0, 1], real_limits=(-40.0, 10.0), freq_limit=5.0)
    assert [t.get_text() for t in axes[0, 1].texts] == ["2 pole(s) outside this view"]


def test_frequency_response_with_phase():
    freq = np.geomspace(0.1, 10.0, 50)
    h = 1.0 / (1.0 + 1j * freq) ** 3  # the phase passes -180 deg
    _, axes = new_figure(2, 1)
    plot_frequency_magnitude(freq, {"h": h}, ax=axes[0, 0], phase_ax=axes[1, 0])
    phase = axes[1, 0].get_lines()[0].get_ydata()
    assert np.all(np.abs(np.diff(phase)) < 180.0) and phase[-1] < -180.0  # a line, unwrapped
    np.testing.assert_allclose(np.exp(1j * np.radians(phase)), h / np.abs(h), atol=1e-12)
    assert axes[1, 0].get_ylabel() == "phase, unwrapped [deg]"


def test_bode_says_unstable_in_title_and_legend_and_dashes_the_curve():
    """A curve whose closed loop is unstable is dashed, its legend entry and the title say so;
    a stable curve is solid and its label unchanged."""
    from rrvctl.exceptions import ParameterError
    from rrvctl.plots import plot_bode

    freq = np.geomspace(0.1, 10.0, 20)
    curves = {"passive": 1.0 / (1.0 + 1j * freq), "pid": 0.1 / (1.0 + 1j * freq)}
    artists = plot_bode(freq, curves, title="H", unstable=("pid",))
    mag_ax = artists[0].axes
    legend = [t.get_text() for t in mag_ax.get_legend().get_texts()]
    assert legend[0] == "passive" and "UNSTABLE" in legend[1] and legend[1].startswith("pid")
    assert "UNSTABLE" in mag_ax.get_title() and mag_ax.get_title().startswith("H")
    styles = [line.get_linestyle() for line in artists]  # magnitude and phase of each curve
    assert styles == ["-", "-", "--", "--"]
    stable = plot_bode(freq, curves, title="H")
    assert "UNSTABLE" not in stable[0].axes.get_title()
    texts = [t.get_text() for t in stable[0].axes.get_legend().get_texts()]
    assert texts == ["passive", "pid"]
    with pytest.raises(ParameterError, match="`unstable` must name curves"):
        plot_bode(freq, curves, unstable=("lqr",))


# check_figure: what a reader cannot read, found in display coordinates after a draw


def _clean_figure():
    """Two distinct curves, a title, the legend outside the axes: nothing to report."""
    fig, axes = new_figure(1, 1, width=6.0, height=3.0)
    ax = axes[0, 0]
    x = np.linspace(0.0, 1.0, 50)
    ax.plot(x, x, label="rising")
    ax.plot(x, 1.0 - x, label="falling")
    ax.set_title("two lines")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return fig, ax, x


def test_a_clean_figure_has_no_defect():
    fig, _, _ = _clean_figure()
    assert check_figure(fig) == []


def test_a_legend_over_a_curve_is_found():
    fig, ax, _ = _clean_figure()
    ax.legend(loc="center")  # both lines cross the centre
    found = check_figure(fig)
    assert found and all(f.startswith("legend over data") for f in found), found
    assert any("'rising'" in f for f in found) and any("'falling'" in f for f in found)


def test_a_legend_over_a_segment_between_two_points_is_found():
    """A straight line of two points under the legend: found by sampling along the line."""
    fig, axes = new_figure(1, 1, width=6.0, height=3.0)
    ax = axes[0, 0]
    ax.plot([0.0, 1.0], [0.5, 0.5], label="level")
    ax.set_ylim(0.0, 1.0)
    ax.set_title("one segment")
    ax.legend(loc="center")
    assert [f[:16] for f in check_figure(fig)] == ["legend over data"]


def test_a_legend_where_no_curve_is_passes():
    fig, axes = new_figure(1, 1, width=6.0, height=3.0)
    ax = axes[0, 0]
    x = np.linspace(0.0, 1.0, 50)
    ax.plot(x, 0.1 * x, label="low")
    ax.set_ylim(0.0, 1.0)
    ax.set_title("room above")
    ax.legend(loc="upper left")
    assert check_figure(fig) == []


def test_overlapping_texts_and_a_text_off_the_figure_are_found():
    fig, ax, _ = _clean_figure()
    ax.text(0.5, 0.5, "first label", transform=ax.transAxes)
    ax.text(0.52, 0.5, "second label", transform=ax.transAxes)
    found = check_figure(fig)
    assert found == ["text overlap: text 'first label' in 'two lines' and text 'second label' "
                     "in 'two lines'"]  # fmt: skip
    fig, ax, _ = _clean_figure()
    ax.text(1.6, 0.5, "far right of the figure", transform=ax.transAxes)
    assert [f[:8] for f in check_figure(fig)] == ["text cut"]


def test_coinciding_curves_with_two_entries_are_found_unless_drawn_apart():
    fig, ax, x = _clean_figure()
    ax.plot(x, x * (1.0 + 1e-6), label="rising again")
    found = check_figure(fig)
    assert found == ["coinciding entries: 'rising' and 'rising again' in 'two lines' are one "
                     "curve to the eye (merge them or draw them apart)"]  # fmt: skip
    fig, ax, x = _clean_figure()
    ax.plot(x, x, label="rising, markers", ls="none", marker="o", mfc="none")
    assert check_figure(fig) == []  # markers over the line: both show


def test_an_axes_without_title_is_found():
    fig, ax, _ = _clean_figure()
    ax.set_title("")
    assert check_figure(fig) == ["no title: axes 0 (y label 'y [m]')"]
    fig, axes = new_figure(2, 1, width=6.0, height=2.0)
    for ax in axes[:, 0]:
        ax.plot([0.0, 1.0], [0.0, 0.1])
    axes[0, 0].set_title("the figure's title")
    assert check_figure(fig) == ["no title: axes 1 (y label '')"]
    axes[1, 0].set_ylabel("a panel [m]")  # a panel of a titled figure, named by its label
    assert check_figure(fig) == []


def test_a_phase_axes_must_be_an_unwrapped_line():
    fig, axes = new_figure(1, 1, width=6.0, height=3.0)
    ax = axes[0, 0]
    f = np.linspace(1.0, 20.0, 200)
    wrapped = np.degrees(np.angle(np.exp(-1j * 2.0 * f)))
    ax.plot(f, wrapped, label="wrapped")
    ax.plot(f, np.degrees(np.unwrap(np.radians(wrapped))) / 100.0, ".", label="dots")
    ax.plot(f, np.degrees(np.unwrap(np.radians(wrapped))), label="unwrapped")
    ax.set_ylabel("phase [deg]")
    ax.set_title("phase")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
    assert check_figure(fig) == [
        "phase not a line: 'wrapped' in 'phase' wraps",
        "phase not a line: 'dots' in 'phase' is dots",
    ]


def test_every_study_figure_is_checked_when_saved(tmp_path):
    """The studies save through one helper, which warns of every defect (an error here)."""
    from rrvctl import load_preset
    from rrvctl.plots import FigureWarning
    from rrvctl.reproduce._study import Context
    from rrvctl.reproduce.studies._common import save

    params = load_preset()
    context = Context(
        params=params, preset=params.name, quick=True, seed=0, workers=1, figures_dir=tmp_path
    )
    fig, ax, _ = _clean_figure()
    assert save(context, fig, "clean.png") == "clean.png"
    ax.legend(loc="center")
    with pytest.warns(FigureWarning, match=r"bad\.png: legend over data"):
        save(context, fig, "bad.png")
