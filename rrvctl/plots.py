"""Figures. The only module that imports matplotlib, and only when a function is called.

Every function takes ``ax=None`` (or ``axes``), draws, and returns the artists it made; none calls
``plt.show()`` or changes global rc settings. No computation happens here: pass results in.
"""

from __future__ import annotations

import os
from collections.abc import Collection, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ._docstrings import fill
from ._io import atomic_path
from .exceptions import ParameterError

__all__ = [
    "FIGURE_CHECKS",
    "FigureWarning",
    "check_figure",
    "merge_coinciding",
    "new_figure",
    "plain_text",
    "plot_bode",
    "plot_receptance",
    "plot_time_histories",
    "save_figure",
    "show_literally",
]


def _new_axes(n: int = 1, *, sharex: bool = True, height: float = 3.2):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.5, height * n), layout="constrained")
    axes = fig.subplots(n, 1, sharex=sharex, squeeze=False)[:, 0]
    return fig, list(axes)


def new_figure(
    nrows: int = 1,
    ncols: int = 1,
    *,
    width: float = 7.5,
    height: float = 3.2,
    sharex: bool = False,
) -> tuple[Any, np.ndarray]:
    """A figure (constrained layout, not attached to pyplot) and its grid of axes.

    Parameters
    ----------
    nrows, ncols : int
        Grid of axes.
    width : float
        Figure width [in].
    height : float
        Height of one row of axes [in].
    sharex : bool
        Share the x axis within each column.

    Returns
    -------
    fig : matplotlib Figure
    axes : ndarray of Axes, shape (nrows, ncols)
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height * nrows), layout="constrained")
    axes = fig.subplots(nrows, ncols, sharex="col" if sharex else False, squeeze=False)
    return fig, axes


def plain_text(text: Any) -> str:
    """``text`` as matplotlib shows it literally: every ``$`` escaped (``\\$``).

    Matplotlib parses the text between two ``$`` as mathtext, and a string from the user (a
    preset's ``name``, a profile's file name) such as ``'a$\\undefinedmacro{x}$b'`` would
    otherwise be parsed as markup, or fail to parse when the figure is drawn. Backslashes
    outside ``$`` are shown as they are.
    """
    return str(text).replace("$", r"\$")


def show_literally(fig: Any, literal: Any) -> None:
    """Escape, in every text of ``fig``, each string of ``literal`` with :func:`plain_text`.

    For figures whose titles, labels, legends or captions embed user strings (a preset's
    name): they are shown as typed, never parsed as mathtext, while the figure's own markup
    (``m/s$^2$``) is kept. Strings without ``$`` change nothing.
    """
    from matplotlib.text import Text

    literal = sorted({str(s) for s in literal if "$" in str(s)}, key=len, reverse=True)
    if not literal:
        return
    for artist in fig.findobj(Text):
        text = artist.get_text()
        new = text
        for s in literal:
            new = new.replace(s, plain_text(s))
        if new != text:
            artist.set_text(new)


def save_figure(fig: Any, path: str | os.PathLike, *, dpi: int = 150, literal: Any = ()) -> Path:
    """Write ``fig`` to ``path`` atomically (see :func:`rrvctl._io.atomic_path`).

    An interrupted or failed save never leaves a half-written image behind. The format comes
    from the extension of ``path`` (PNG if it has none).

    Parameters
    ----------
    fig : matplotlib Figure
    path : str or path-like
    dpi : int, default 150
        Resolution of raster formats [dots per inch].
    literal : iterable of str, optional
        User strings in the figure's texts to show as typed (see :func:`show_literally`).
    """
    show_literally(fig, literal)
    path = Path(path)
    suffix = path.suffix or ".png"
    with atomic_path(path, suffix=suffix) as tmp:
        fig.savefig(tmp, dpi=dpi, format=suffix.lstrip("."))
    return path


FIGURE_CHECKS = (
    "no title",
    "legend over data",
    "text overlap",
    "text cut",
    "coinciding entries",
    "phase not a line",
)
"""What :func:`check_figure` looks for, each the first words of its messages."""


class FigureWarning(UserWarning):
    """A figure has a defect a reader would stumble on (:func:`check_figure`)."""


_PX = 1.0  # [px] what a reader cannot resolve on a 150 dpi figure: the checks' tolerance


def _drawn_points(ax: Any, step: float = 2.0) -> list[tuple[str, np.ndarray]]:
    """Per visible line or scatter of ``ax``, its label and the display coordinates [px]
    of every point drawn inside the axes (a line sampled every ``step`` px along it)."""
    from matplotlib.collections import LineCollection, PathCollection
    from matplotlib.lines import Line2D

    box = ax.bbox
    out = []

    def inside(xy: np.ndarray) -> np.ndarray:
        xy = xy[np.all(np.isfinite(xy), axis=1)]
        keep = (
            (xy[:, 0] > box.x0 + _PX)
            & (xy[:, 0] < box.x1 - _PX)
            & (xy[:, 1] > box.y0 + _PX)
            & (xy[:, 1] < box.y1 - _PX)
        )
        return xy[keep]

    def along(xy: np.ndarray) -> np.ndarray:
        if len(xy) < 2:
            return xy
        a, b = xy[:-1], xy[1:]
        length = np.hypot(*(b - a).T)
        n = np.where(np.isfinite(length), np.clip(length / step, 1, 5000), 1).astype(int)
        seg = np.repeat(np.arange(len(n)), n)
        t = (np.arange(len(seg)) - np.repeat(np.cumsum(n) - n, n) + 1) / n[seg]
        return np.concatenate([xy[:1], a[seg] + t[:, None] * (b - a)[seg]])

    for artist in ax.get_children():
        if not artist.get_visible():
            continue
        if isinstance(artist, Line2D):
            xy = artist.get_transform().transform(np.asarray(artist.get_xydata(), float))
            if artist.get_linestyle() not in ("None", "", " ", "none"):
                xy = along(xy)
            out.append((artist.get_label(), inside(xy)))
        elif isinstance(artist, PathCollection):
            offsets = np.asarray(artist.get_offsets(), float)
            if offsets.size:
                xy = artist.get_offset_transform().transform(offsets)
                out.append((artist.get_label(), inside(xy)))
        elif isinstance(artist, LineCollection):
            transform = artist.get_transform()
            for path in artist.get_paths():
                out.append((artist.get_label(), inside(along(transform.transform(path.vertices)))))
    return out


def _texts(fig: Any, renderer: Any) -> list[tuple[str, Any]]:
    """Every visible non-empty text of ``fig`` (titles, labels, drawn tick labels,
    annotations, legends as one box), named, with its display box."""
    from matplotlib.text import Text

    found: list[tuple[str, Any]] = []
    seen: set[int] = set()

    def add(name: str, artist: Any) -> None:
        if artist is None or not artist.get_visible() or id(artist) in seen:
            return
        seen.add(id(artist))
        if isinstance(artist, Text) and not artist.get_text().strip():
            return
        found.append((name, artist.get_window_extent(renderer)))

    if fig._suptitle is not None:
        add("suptitle", fig._suptitle)
    for t in fig.texts:
        add(f"figure text {t.get_text()[:30]!r}", t)
    for leg in fig.legends:
        add("figure legend", leg)
    for i, ax in enumerate(fig.axes):
        if not ax.get_visible():
            continue
        name = ax.get_title() or f"axes {i}"
        for t in (ax.title, ax._left_title, ax._right_title):
            add(f"title {t.get_text()[:30]!r}", t)
        if ax.axison:
            add(f"x label of {name!r}", ax.xaxis.label)
            add(f"y label of {name!r}", ax.yaxis.label)
            for axis, which in ((ax.xaxis, "x"), (ax.yaxis, "y")):
                for tick in axis._update_ticks():  # the ticks drawn
                    for label in (tick.label1, tick.label2):
                        add(f"{which} tick {label.get_text()!r} of {name!r}", label)
        for t in ax.texts:
            add(f"text {t.get_text()[:30]!r} in {name!r}", t)
        add(f"legend of {name!r}", ax.get_legend())
    return found


def _coincide(a: np.ndarray, b: np.ndarray) -> bool:
    """Two drawn curves [px] within :data:`_PX` of each other over their common x range."""
    if len(a) < 2 or len(b) < 2:
        return False
    if len(a) == len(b) and np.allclose(a, b, atol=_PX, rtol=0.0):
        return True
    if np.all(np.diff(a[:, 0]) > 0) and np.all(np.diff(b[:, 0]) > 0):
        lo, hi = max(a[0, 0], b[0, 0]), min(a[-1, 0], b[-1, 0])
        if hi - lo < 10 * _PX:
            return False
        x = a[(a[:, 0] >= lo) & (a[:, 0] <= hi), 0]
        return bool(np.all(np.abs(np.interp(x, b[:, 0], b[:, 1]) - np.interp(x, *a.T)) < _PX))
    return False


def _apart(a: Any, b: Any) -> bool:
    """Two lines a reader tells apart where they coincide (``a`` drawn first): different
    markers, the same marker in sizes 1.5 pt apart or one hollow and one filled (a ring round
    a dot), or ``a`` 1 pt wider (a halo round ``b``)."""
    if a.get_marker() != b.get_marker():
        return True
    if a.get_linewidth() - b.get_linewidth() >= 1.0:  # drawn first (a), a halo round b
        return True
    if a.get_marker() in ("None", "", " ", None):
        return False
    return abs(a.get_markersize() - b.get_markersize()) >= 1.5 or (
        a.get_fillstyle() != b.get_fillstyle()
    )


def merge_coinciding(
    curves: Sequence[tuple[str, Any, Any]], *, rtol: float = 5e-3
) -> list[tuple[str, Any, Any]]:
    """Curves that coincide on a figure merged into one, their labels joined.

    Parameters
    ----------
    curves : sequence of (label, x, y)
        Curves to draw, in order; ``x`` and ``y`` arrays of one curve have the same length.
    rtol : float
        Two curves on the same ``x`` coincide when they differ by at most ``rtol`` times the
        largest ``|y|`` of all the curves (0.5 %: a fraction of a line width on a figure).

    Returns
    -------
    list of (label, x, y)
        One per group of coinciding curves, the first curve of the group, labelled
        ``"a, b and c (they coincide)"``; a curve that coincides with no other keeps its label.
    """
    scale = max((float(np.nanmax(np.abs(y))) for _, _, y in curves if np.size(y)), default=0.0)
    groups: list[list[tuple[str, Any, Any]]] = []
    for label, x, y in curves:
        for group in groups:
            _, x0, y0 = group[0]
            if (
                np.shape(x0) == np.shape(x)
                and np.allclose(x0, x, rtol=1e-12, atol=0.0)
                and np.nanmax(np.abs(np.asarray(y) - y0), initial=0.0) <= rtol * scale
            ):
                group.append((label, x, y))
                break
        else:
            groups.append([(label, x, y)])
    merged = []
    for group in groups:
        labels = [g[0] for g in group]
        if len(labels) > 1:
            label = ", ".join(labels[:-1]) + f" and {labels[-1]} (they coincide)"
        else:
            label = labels[0]
        merged.append((label, group[0][1], group[0][2]))
    return merged


def check_figure(fig: Any) -> list[str]:
    """What a reader cannot read in ``fig``, in words (an empty list: nothing found).

    Draws ``fig`` and looks, in display coordinates, for the defects of
    :data:`FIGURE_CHECKS`: a figure without a title, or an axes with neither a title nor
    (in a titled figure, a panel) a y label (a colour bar excepted); a legend whose
    box covers a plotted point (lines sampled every 2 px, markers, scatter points inside the
    axes); two texts (titles, axis labels, drawn tick labels, annotations, legends) whose
    boxes overlap, or one cut by the figure's edge; two legend entries whose curves coincide
    (within 1 px everywhere, drawn alike: only the one drawn last shows; see
    :func:`merge_coinciding`); a phase axes
    (its y label says phase) drawn as dots or wrapped (a jump of 180 deg or more between
    neighbouring points).

    Parameters
    ----------
    fig : matplotlib Figure

    Returns
    -------
    list of str
        One message per defect, each starting with its kind of :data:`FIGURE_CHECKS`.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.lines import Line2D

    canvas = fig.canvas if hasattr(fig.canvas, "get_renderer") else FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    found: list[str] = []
    drawn = {ax: _drawn_points(ax) for ax in fig.axes if ax.get_visible()}
    titled = bool(fig._suptitle and fig._suptitle.get_text()) or any(
        ax.get_title(loc) for ax in drawn for loc in ("center", "left")
    )
    for i, ax in enumerate(drawn):
        name = ax.get_title() or f"axes {i}"
        is_colorbar = hasattr(ax, "_colorbar")
        twin_titled = any(
            other is not ax and other.bbox.bounds == ax.bbox.bounds and other.get_title()
            for other in drawn
        )
        if not (ax.get_title() or ax.get_title("left") or ax.get_title("right")):
            if not (is_colorbar or twin_titled or (titled and ax.get_ylabel())):
                found.append(f"no title: axes {i} (y label {ax.get_ylabel()!r})")
        legends = [ax.get_legend()] if ax.get_legend() else []
        if ax is next(iter(drawn)):
            legends += list(fig.legends)
        for leg in legends:
            box = leg.get_window_extent(renderer).padded(-_PX)
            for label, xy in (item for points in drawn.values() for item in points):
                covered = int(
                    np.sum(
                        (xy[:, 0] > box.x0)
                        & (xy[:, 0] < box.x1)
                        & (xy[:, 1] > box.y0)
                        & (xy[:, 1] < box.y1)
                    )
                )
                if covered:
                    found.append(
                        f"legend over data: the legend of {name!r} covers {covered} point(s) "
                        f"of {label!r}"
                    )
        labelled = [
            line
            for line in ax.get_lines()
            if line.get_visible() and not line.get_label().startswith("_")
        ]
        px = {line: line.get_transform().transform(line.get_xydata()) for line in labelled}
        for k, a in enumerate(labelled):
            for b in labelled[k + 1 :]:
                if not _apart(a, b) and _coincide(px[a], px[b]):
                    found.append(
                        f"coinciding entries: {a.get_label()!r} and {b.get_label()!r} in "
                        f"{name!r} are one curve to the eye (merge them or draw them apart)"
                    )
        if "phase" in ax.get_ylabel().lower():
            for line in ax.get_lines():
                y = np.asarray(line.get_ydata(), float)
                if line.get_label().startswith("_") or len(y) <= 3:
                    continue
                if not isinstance(line, Line2D) or line.get_linestyle() in ("None", "", " "):
                    found.append(f"phase not a line: {line.get_label()!r} in {name!r} is dots")
                elif np.nanmax(np.abs(np.diff(y)), initial=0.0) >= 180.0:
                    found.append(f"phase not a line: {line.get_label()!r} in {name!r} wraps")
    texts = _texts(fig, renderer)
    page = fig.bbox.padded(_PX)
    for k, (a, box_a) in enumerate(texts):
        if not (page.contains(box_a.x0, box_a.y0) and page.contains(box_a.x1, box_a.y1)):
            found.append(f"text cut: {a} runs off the figure")
        for b, box_b in texts[k + 1 :]:
            inner_a, inner_b = box_a.padded(-_PX), box_b.padded(-_PX)
            if inner_a.width > 0 and inner_b.width > 0 and inner_a.overlaps(inner_b):
                found.append(f"text overlap: {a} and {b}")
    return found


def plot_receptance(result: Any, ax: Any = None) -> list:
    """Receptance magnitude [m/N] against frequency [Hz], log-log.

    Parameters
    ----------
    result : rrvctl.frequency.Receptance
    ax : matplotlib Axes, optional
    """
    if ax is None:
        _, (ax,) = _new_axes(1, height=4.0)
    lines = ax.loglog(result.freq_hz, result.magnitude, label=f"rail top, {result.at}")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("receptance |w/F| [m/N]")
    ax.set_title(
        f"Track receptance at {result.at} (x = {result.position:.2f} m), "
        f"static stiffness {result.static_stiffness / 1e6:.1f} MN/m"
    )
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    return lines


_FREQUENCY_RESPONSES = """
    freq_hz : ndarray
        [Hz]
    responses : dict of str to ndarray of complex
        Label -> response at ``freq_hz``.
"""
"""The parameters of the frequency-response plots :func:`plot_bode` and
:func:`plot_frequency_magnitude`."""


@fill(frequency_responses=_FREQUENCY_RESPONSES)
def plot_bode(
    freq_hz: np.ndarray,
    responses: dict[str, np.ndarray],
    *,
    title: str = "",
    ylabel: str = "magnitude",
    unit: str | None = None,
    axes: Any = None,
    unstable: Collection[str] = (),
) -> list:
    """Bode plot (magnitude in dB, phase in degrees) of one or more complex responses.

    Parameters
    ----------
    %(frequency_responses)s
    title, ylabel : str
    unit : str, optional
        Unit of the responses, e.g. ``"(m/s^2)/m"``: the magnitude axis reads
        ``"<ylabel> [dB re 1 <unit>]"`` (``"<ylabel> [dB]"`` without it).
    axes : pair of matplotlib Axes, optional
    unstable : collection of str, optional
        Labels of ``responses`` whose closed loop is unstable: drawn dashed, their legend entry
        and the title say "unstable" (the response of an unstable loop is no steady state; a
        reader must not take its curve for a result).

    Returns
    -------
    list of matplotlib artists
        The magnitude and phase lines, in the order of ``responses``.
    """
    unknown = sorted(set(unstable) - set(responses))
    if unknown:
        raise ParameterError(
            f"`unstable` must name curves of `responses` ({', '.join(responses)}); got "
            f"{', '.join(map(repr, unknown))}"
        )
    if axes is None:
        _, axes = _new_axes(2)
    mag_ax, phase_ax = axes
    artists = []
    for label, h in responses.items():
        h = np.asarray(h)
        style: dict[str, Any] = {"label": label}
        if label in unstable:
            style = {"label": f"{label}: UNSTABLE loop (no steady state)", "linestyle": "--"}
        artists += mag_ax.semilogx(freq_hz, 20 * np.log10(np.maximum(np.abs(h), 1e-300)), **style)
        artists += phase_ax.semilogx(freq_hz, np.degrees(np.unwrap(np.angle(h))), **style)
    mag_ax.set_ylabel(f"{ylabel} [dB re 1 {unit}]" if unit else f"{ylabel} [dB]")
    phase_ax.set_ylabel("phase [deg]")
    phase_ax.set_xlabel("frequency [Hz]")
    if unstable:
        which = ", ".join(label for label in responses if label in unstable)
        title = (
            f"{title}\n{which}: closed loop UNSTABLE"
            if title
            else (f"{which}: closed loop UNSTABLE")
        )
    if title:
        mag_ax.set_title(title)
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
    mag_ax.legend()
    return artists


# --------------------------------------------------------------------------------------------
# axis labels from signal names

__all__ += ["add_caption", "signal_label", "signal_scale", "signal_words"]

_QUANTITIES = {
    # quantity: (words, display unit, scale from SI)
    "z": ("vertical displacement", "mm", 1e3),
    "vel_z": ("vertical velocity", "m/s", 1.0),
    "acc_z": ("vertical acceleration", "m/s$^2$", 1.0),
    "pitch": ("pitch angle", "mrad", 1e3),
    "vel_pitch": ("pitch rate", "rad/s", 1.0),
    "acc_pitch": ("pitch acceleration", "rad/s$^2$", 1.0),
    "force": ("wheel-rail force", "kN", 1e-3),
    "stroke": ("stroke", "mm", 1e3),
    "irregularity": ("irregularity", "mm", 1e3),
    "profile": ("track profile", "mm", 1e3),
    "front": ("front actuator force", "kN", 1e-3),
    "rear": ("rear actuator force", "kN", 1e-3),
    "w": ("rail deflection", "mm", 1e3),
}


def _body_words(body: str) -> str:
    """``carbody`` -> ``car-body``, ``bogie1`` -> ``bogie 1``, ``contact2`` -> ``wheel 2``."""
    stem = body.rstrip("0123456789")
    number = body[len(stem) :]
    words = {
        "carbody": "car-body",
        "bogie": "bogie",
        "wheelset": "wheelset",
        "contact": "wheel",
        "secondary": "secondary suspension",
        "primary": "primary suspension",
        "actuator": "",
        "rail": "",
        "track": "",
    }.get(stem, stem)
    return f"{words} {number}".strip() if number else words


def _split(name: str) -> tuple[str, str, str]:
    """(body, quantity, node) of a signal name in either spelling (``rail.w[12]``: node 12)."""
    body, dot, quantity = name.partition(".")
    if not dot:  # python-control's spelling: carbody_acc_z
        body, _, quantity = name.partition("_")
    node = ""
    if "[" in quantity:
        quantity, _, node = quantity.partition("[")
        node = node.rstrip("]")
    return body, quantity, node


def signal_words(name: str) -> str:
    """A signal in words: ``"carbody.acc_z"`` -> ``"car-body vertical acceleration"``,
    ``"contact1.force"`` -> ``"wheel-rail force, wheel 1"``, ``"actuator.front"`` ->
    ``"front actuator force"``, ``"rail.w[12]"`` -> ``"rail deflection at node 12"``; a name
    it does not know, as it is."""
    body, quantity, node = _split(name)
    if quantity not in _QUANTITIES:
        return name
    words = _QUANTITIES[quantity][0]
    where = _body_words(body)
    if body.startswith("contact") and quantity in ("force", "irregularity"):
        return f"{words}, {where}"
    if node:
        return f"{words} at node {node}"
    return f"{where} {words}".strip()


def signal_scale(name: str) -> float:
    """Factor from the signal's SI unit to the unit its axis shows (1e3 for mm, 1e-3 for kN)."""
    _, quantity, _ = _split(name)
    return _QUANTITIES.get(quantity, ("", "", 1.0))[2]


def _display_unit(name: str) -> str:
    _, quantity, _ = _split(name)
    return _QUANTITIES.get(quantity, ("", "", 1.0))[1]


def signal_label(name: str, *, wrap: int | None = None) -> str:
    """Axis label of a signal: words and the unit shown, e.g. ``"carbody.acc_z"`` ->
    ``"car-body vertical acceleration [m/s$^2$]"``; plot ``result[name] * signal_scale(name)``.

    ``wrap``: break the words into lines of about that many characters (the unit stays with
    the last word), for the short y axes of stacked panels.
    """
    import textwrap

    unit = _display_unit(name)
    words = signal_words(name)
    label = f"{words} [{unit}]" if unit else words
    if wrap is None:
        return label
    return "\n".join(textwrap.wrap(label, wrap, break_on_hyphens=False))


def add_caption(fig: Any, text: str, *, width: int = 150) -> Any:
    """A caption under the axes of ``fig`` (small, wrapped to ``width`` characters): what a
    reader must know to read the figure (hidden curves, staircase traces, floors)."""
    import textwrap

    return fig.supxlabel(textwrap.fill(text, width), fontsize=7.5, ha="center", color="0.25")


def plot_time_histories(
    results: dict[str, Any],
    names: list[str] | None = None,
    *,
    axes: Any = None,
) -> list:
    """Time histories of named signals, one panel per signal, several runs overlaid.

    Parameters
    ----------
    results : dict of str to SimulationResult
        Legend label -> result (e.g. ``{"linear": r1, "nonlinear": r2}``).
    names : list of str, optional
        Signals (default car-body accelerations and the leading contact force).
    axes : sequence of matplotlib Axes, optional
        One per name.
    """
    names = names or ["carbody.acc_z", "carbody.acc_pitch", "contact1.force"]
    if axes is None:
        _, axes = _new_axes(len(names), height=2.4)
    artists = []
    styles = ["-", "--", ":", "-."]
    for (label, result), style in zip(results.items(), styles * 4, strict=False):
        for ax, name in zip(axes, names, strict=True):
            artists += ax.plot(
                result.time, result[name] * signal_scale(name), style, lw=1.2, label=label
            )
            ax.set_ylabel(signal_label(name, wrap=24))
    for ax in axes:
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    if len(results) > 1 or any(results):
        axes[0].legend(loc="upper right")
    return artists


# --------------------------------------------------------------------------------------------
# stochastic ride analysis

__all__ += ["plot_speed_sweep"]

_SWEEP_LABELS = {
    "rms": "r.m.s. car-body acceleration [m/s$^2$]",
    "weighted_rms": "Wk-weighted r.m.s. car-body acceleration [m/s$^2$]",
    "weighted_rms_wb": "Wb-weighted r.m.s. car-body acceleration [m/s$^2$]",
    "sperling_wz": "Sperling ride index Wz [-]",
    "nmv": "vertical mean comfort index N$_{MV}$ [-]",
}


def plot_speed_sweep(sweep: Any, metric: str = "weighted_rms", ax: Any = None) -> list:
    """A ride metric against speed, one line per controller.

    Parameters
    ----------
    sweep : rrvctl.stochastic.SpeedSweep
    metric : str
        A name of :data:`rrvctl.stochastic.METRICS` or an output (its r.m.s.), e.g.
        ``"secondary1.stroke"``.
    ax : matplotlib Axes, optional

    Returns
    -------
    list
        The lines (and, for a Monte Carlo sweep, the error-bar containers of +- one standard
        deviation over the seeds).
    """
    if ax is None:
        _, (ax,) = _new_axes(1, height=4.0)
    values = sweep.table(metric)
    spread = sweep.spread(metric)
    artists: list = []
    for i, label in enumerate(sweep.controllers):
        if spread is None:
            artists += ax.plot(sweep.speeds, values[i], "o-", lw=1.4, ms=4, label=label)
        else:
            artists.append(
                ax.errorbar(
                    sweep.speeds,
                    values[i],
                    yerr=spread[i],
                    fmt="o-",
                    lw=1.4,
                    ms=4,
                    capsize=3,
                    label=label,
                )
            )
    units = {"acc_z": "m/s$^2$", "acc_pitch": "rad/s$^2$", "z": "m", "pitch": "rad"}
    unit = {**units, "stroke": "m", "force": "N"}.get(metric.split(".", 1)[-1])
    ylabel = _SWEEP_LABELS.get(metric, f"r.m.s. {metric}" + (f" [{unit}]" if unit else ""))
    ax.set_xlabel("speed [m/s]")
    ax.set_ylabel(ylabel)
    ax.set_title(f"{metric} against speed ({sweep.method})")
    ax.grid(True, alpha=0.3)
    ax.legend()
    return artists


# --------------------------------------------------------------------------------------------
# control studies of ``rrvctl reproduce`` (Figs. 10-14 and beyond the paper)

__all__ += [
    "plot_crossover_study",
    "plot_frequency_magnitude",
    "plot_ga_convergence",
    "plot_poles",
    "plot_runs",
    "plot_speed_sweep_comparison",
]


def plot_runs(
    results: dict[str, Any],
    names: list[str],
    *,
    styles: dict[str, dict[str, Any]] | None = None,
    axes: Any = None,
) -> list:
    """Time histories of named signals, one panel per signal, each run with its own style.

    Like :func:`plot_time_histories`, with the line style of every run given (e.g. one
    colour per controller or speed, solid for the linear and dashed for the nonlinear contact).

    Parameters
    ----------
    results : dict of str to SimulationResult
        Legend label -> result.
    names : list of str
        Signals, one panel each (``carbody.acc_z`` [m/s^2], ``actuator.front`` [N, drawn in kN]).
    styles : dict of str to dict, optional
        Label -> keyword arguments of ``Axes.plot`` (``color``, ``ls``, ``lw`` ...), and
        ``marker_count``: about that many markers evenly spread in time (a run drawn as sparse
        markers over another it coincides with).
    axes : sequence of matplotlib Axes, optional
        One per name.
    """
    if axes is None:
        _, axes = _new_axes(len(names), height=2.4)
    styles = styles or {}
    artists = []
    for label, result in results.items():
        style = {"lw": 1.2, **styles.get(label, {})}
        count = style.pop("marker_count", None)
        if count:
            style["markevery"] = max(1, len(result.time) // int(count))
        for ax, name in zip(axes, names, strict=True):
            artists += ax.plot(result.time, result[name] * signal_scale(name), label=label, **style)
            ax.set_ylabel(signal_label(name, wrap=24))
    for ax in axes:
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    # beside the axes, where no curve is
    axes[0].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")
    return artists


def plot_crossover_study(
    study: Any, ax: Any = None, *, paper_fraction: float | None = None
) -> list:
    """Best GA cost against the crossover fraction (the paper's Fig. 10).

    Parameters
    ----------
    study : rrvctl.tuning.studies.CrossoverStudy
        Each seed's best cost as a dot, the median over the seeds as a line.
    ax : matplotlib Axes, optional
    paper_fraction : float, optional
        The fraction the paper chose (Table 1), marked by a vertical line.
    """
    if ax is None:
        _, (ax,) = _new_axes(1, height=4.0)
    costs = study.costs
    fractions = np.asarray(study.fractions)
    artists: list = []
    for j in range(len(study.seeds)):
        label = "best cost of each seed" if j == 0 else None
        artists += ax.plot(fractions, costs[:, j], "o", ms=4, alpha=0.6, color="C0", label=label)
    if len(study.seeds) > 1:
        artists += ax.plot(fractions, study.median, "-", color="C0", lw=1.4, label="median")
    if paper_fraction is not None:
        artists.append(
            ax.axvline(paper_fraction, color="C3", ls="--", lw=1.0, label="paper's choice")
        )
    artists.append(ax.axvline(study.best_fraction, color="C2", ls=":", lw=1.4, label="best here"))
    unit = "m + m s" if study.channel == "u1" else "rad + rad s"
    ax.set_xlabel("crossover fraction [-]")
    ax.set_ylabel(f"best cost CF [{unit}]")
    ax.set_title(f"{study.channel}: best cost against crossover fraction")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    return artists


def plot_ga_convergence(
    history: np.ndarray,
    mean_history: np.ndarray,
    ax: Any = None,
    *,
    title: str = "",
    unit: str = "",
    decades: float = 3.0,
) -> list:
    """Best and mean cost of each GA generation (the paper's Fig. 11), log scale.

    The mean includes penalised (unstable or failed) candidates. The axis stops ``decades``
    above the largest best cost; a mean beyond it is not dropped: it is drawn as a triangle on
    the top edge, one note beside the marks gives their generations and values, and the
    legend says so.

    Parameters
    ----------
    history, mean_history : ndarray, shape (n_generations,)
        Best and mean cost after each generation (:class:`rrvctl.tuning.ga.GAResult`).
    ax : matplotlib Axes, optional
    title, unit : str
    decades : float
        Height of the axis above the largest best cost, in decades.
    """
    if ax is None:
        _, (ax,) = _new_axes(1, height=4.0)
    history = np.asarray(history, dtype=float)
    mean_history = np.asarray(mean_history, dtype=float)
    generations = np.arange(1, len(history) + 1)
    artists = ax.semilogy(generations, history, "-", color="C0", lw=1.6, label="best")
    best_top = float(np.max(history))
    inside = mean_history < 10**decades * best_top
    if np.any(inside):
        artists += ax.semilogy(
            generations[inside], mean_history[inside], ".", color="C1", ms=5, label="mean"
        )
    top = 1.5 * max(best_top, float(np.max(mean_history[inside])) if np.any(inside) else best_top)
    if not np.all(inside):
        top = max(top, 10 ** (0.5 * decades) * best_top)  # room for the marks
    ax.set_ylim(0.8 * float(np.min(history)), top)
    if not np.all(inside):
        edge = top / 1.15
        artists += ax.semilogy(
            generations[~inside],
            np.full(np.count_nonzero(~inside), edge),
            "^",
            color="C3",
            ms=6,
            label="mean off scale (penalised candidates)",
        )
        off = generations[~inside]
        runs = np.split(off, np.flatnonzero(np.diff(off) > 1) + 1)
        where = ", ".join(f"{r[0]}" if r.size == 1 else f"{r[0]}-{r[-1]}" for r in runs)
        values = mean_history[~inside]
        # one note for all the marks (a value under each would overlap its neighbours')
        artists.append(
            ax.annotate(
                f"mean off scale at generation{'s' if off.size > 1 else ''} {where}: "
                f"{np.min(values):.1e} to {np.max(values):.1e}"
                if off.size > 1
                else f"mean off scale at generation {where}: {values[0]:.1e}",
                (float(off[-1]), edge),
                xytext=(8, 0),
                textcoords="offset points",
                ha="left",
                va="center",
                fontsize=7,
                color="C3",
            )
        )
    ax.set_xlabel("generation [-]")
    ax.set_ylabel(f"cost CF [{unit}]" if unit else "cost CF")
    if title:
        ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="small", loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=3)
    return artists


def plot_poles(
    poles: dict[str, np.ndarray],
    ax: Any = None,
    *,
    styles: dict[str, dict[str, Any]] | None = None,
    real_limits: tuple[float, float] | None = None,
    freq_limit: float | None = None,
    symlog: float | None = None,
) -> list:
    """Poles in the s-plane: real part [1/s] against imaginary part in Hz (upper half).

    Real poles sit on the real axis, drawn whole (the frequency axis starts a little below
    zero). Poles outside the limits are counted in a note on the axes, never dropped silently.

    Parameters
    ----------
    poles : dict of str to ndarray of complex
        Label -> poles [rad/s]; those with a negative imaginary part are left out.
    ax : matplotlib Axes, optional
    styles : dict of str to dict, optional
        Label -> keyword arguments of ``Axes.plot`` (``marker``, ``color`` ...).
    real_limits : (float, float), optional
        Range of the real axis [1/s]; default: every pole, with a margin.
    freq_limit : float, optional
        Top of the imaginary axis [Hz]; default: every pole.
    symlog : float, optional
        A symmetric-log real axis, linear within ``+-symlog`` [1/s]: slow and fast poles on one
        axis.
    """
    if ax is None:
        _, (ax,) = _new_axes(1, height=4.5)
    styles = styles or {}
    artists: list = [ax.axvline(0.0, color="0.3", lw=0.8)]
    upper = {}
    for label, p in poles.items():
        p = np.asarray(p, dtype=complex)
        upper[label] = p = p[p.imag >= 0.0]
        style = {"ls": "none", "marker": "x", "ms": 6, **styles.get(label, {})}
        artists += ax.plot(p.real, p.imag / (2 * np.pi), label=label, **style)
    every = np.concatenate([p for p in upper.values()] or [np.zeros(0, complex)])
    if symlog is not None:
        ax.set_xscale("symlog", linthresh=symlog)
    if real_limits is None and every.size:
        lo, hi = min(float(np.min(every.real)), 0.0), max(float(np.max(every.real)), 0.0)
        if symlog is not None:
            real_limits = (1.6 * min(lo, -symlog), 1.6 * hi + symlog)
        else:
            span = max(hi - lo, 1.0)
            real_limits = (lo - 0.06 * span, hi + 0.06 * span)
    if real_limits is not None:
        ax.set_xlim(*real_limits)
    top = freq_limit
    if top is None:
        top = 1.08 * float(np.max(every.imag)) / (2 * np.pi) if every.size else 1.0
    ax.set_ylim(-0.035 * top, top)
    ax.axhline(0.0, color="0.6", lw=0.6)
    lo, hi = ax.get_xlim()
    outside = int(
        np.count_nonzero((every.real < lo) | (every.real > hi) | (every.imag / (2 * np.pi) > top))
    )
    if outside:
        artists.append(
            ax.text(
                0.01,
                0.99,
                f"{outside} pole(s) outside this view",
                transform=ax.transAxes,
                ha="left",
                va="top",
                fontsize=7,
                color="0.3",
            )
        )
    ax.set_xlabel(
        "real part [1/s]" + (f" (symmetric log, linear within +-{symlog:g})" if symlog else "")
    )
    ax.set_ylabel("imaginary part / 2$\\pi$ [Hz]")
    ax.grid(True, alpha=0.3)
    # under the axes, where no pole is
    ax.legend(fontsize="small", loc="upper center", bbox_to_anchor=(0.5, -0.16), ncols=3)
    return artists


@fill(frequency_responses=_FREQUENCY_RESPONSES)
def plot_frequency_magnitude(
    freq_hz: np.ndarray,
    responses: dict[str, np.ndarray],
    ax: Any = None,
    *,
    ylabel: str = "magnitude",
    points: dict[str, tuple[np.ndarray, np.ndarray]] | None = None,
    title: str = "",
    phase_ax: Any = None,
) -> list:
    """Magnitude of complex frequency responses, log-log, with optional measured points; with
    ``phase_ax``, their phase below it (a Bode plot with the magnitude in its own unit).

    Parameters
    ----------
    %(frequency_responses)s
    ax : matplotlib Axes, optional
    ylabel : str
        Label of the magnitude axis (with its unit).
    points : dict of str to (ndarray, ndarray), optional
        Label -> (frequencies [Hz], magnitudes), e.g. amplitudes of time-domain runs.
    title : str
    phase_ax : matplotlib Axes, optional
        Where to draw the phase [deg], unwrapped: a line (a response through wheelbase
        delays turns by many revolutions; wrapped, it would be a cloud of dots).
    """
    if ax is None:
        _, (ax,) = _new_axes(1, height=4.0)
    artists: list = []
    for i, (label, h) in enumerate(responses.items()):
        h = np.asarray(h)
        artists += ax.loglog(freq_hz, np.abs(h), lw=1.4, color=f"C{i}", label=label)
        if phase_ax is not None:
            artists += phase_ax.semilogx(
                freq_hz, np.degrees(np.unwrap(np.angle(h))), lw=1.2, color=f"C{i}", label=label
            )
    if phase_ax is not None:
        phase_ax.set_xlabel("frequency [Hz]")
        phase_ax.set_ylabel("phase, unwrapped [deg]")
        phase_ax.grid(True, which="both", alpha=0.3)
    markers = ["o", "s", "^", "D", "v", "P"]
    for (label, (f, m)), marker in zip((points or {}).items(), markers * 4, strict=False):
        artists += ax.loglog(
            f, m, ls="none", marker=marker, ms=7, mfc="none", mew=1.4, color="k", label=label
        )
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return artists


def plot_speed_sweep_comparison(
    spectral: Any, montecarlo: Any, metric: str = "weighted_rms", ax: Any = None
) -> list:
    """A ride metric against speed: the spectral sweep as lines, Monte Carlo as error bars.

    Each controller keeps one colour in both; the error bars are +- one standard deviation
    over the seeds. The first controller, the reference (passive), is drawn as a wide pale band
    behind the others.

    Parameters
    ----------
    spectral, montecarlo : rrvctl.stochastic.SpeedSweep
        The same controllers (labels), spectral and Monte Carlo.
    metric : str
        A name of :data:`rrvctl.stochastic.METRICS`.
    ax : matplotlib Axes, optional
    """
    if ax is None:
        _, (ax,) = _new_axes(1, height=4.0)
    lines = spectral.table(metric)
    values = montecarlo.table(metric)
    spread = montecarlo.spread(metric)
    artists: list = []
    for i, label in enumerate(spectral.controllers):
        # the first controller (the reference, passive) wide and pale behind the others: a
        # controller that changes nothing shows as a thin line inside its band
        width = {"lw": 3.2, "alpha": 0.45} if i == 0 else {"lw": 1.4}
        artists += ax.semilogy(
            spectral.speeds, lines[i], "-", color=f"C{i}", label=f"{label}, spectral", **width
        )
        if label in montecarlo.controllers:
            k = montecarlo.controllers.index(label)
            artists.append(
                ax.errorbar(
                    montecarlo.speeds,
                    values[k],
                    yerr=None if spread is None else spread[k],
                    fmt="o",
                    mfc="none",
                    color=f"C{i}",
                    capsize=3,
                    label=f"{label}, Monte Carlo",
                )
            )
    ax.set_xlabel("speed [m/s]")
    ax.set_ylabel(_SWEEP_LABELS.get(metric, metric))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="x-small", ncol=2)
    return artists
