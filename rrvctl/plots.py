"""Figures. The only module that imports matplotlib, and only when a function is called.

Every function takes ``ax=None`` (or ``axes``), draws, and returns the artists it made; none calls
``plt.show()`` or changes global rc settings. No computation happens here: pass results in.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from ._io import atomic_path

__all__ = [
    "new_figure",
    "plot_bode",
    "plot_receptance",
    "plot_time_histories",
    "save_figure",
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


def save_figure(fig: Any, path: str | os.PathLike, *, dpi: int = 150) -> Path:
    """Write ``fig`` to ``path`` atomically (see :func:`rrvctl._io.atomic_path`).

    An interrupted or failed save never leaves a half-written image behind. The format comes
    from the extension of ``path`` (PNG if it has none).
    """
    path = Path(path)
    suffix = path.suffix or ".png"
    with atomic_path(path, suffix=suffix) as tmp:
        fig.savefig(tmp, dpi=dpi, format=suffix.lstrip("."))
    return path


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


def plot_bode(
    freq_hz: np.ndarray,
    responses: dict[str, np.ndarray],
    *,
    title: str = "",
    ylabel: str = "magnitude",
    unit: str | None = None,
    axes: Any = None,
) -> list:
    """Bode plot (magnitude in dB, phase in degrees) of one or more complex responses.

    Parameters
    ----------
    freq_hz : ndarray
        [Hz]
    responses : dict of str to ndarray of complex
        Label -> response at ``freq_hz``.
    title, ylabel : str
    unit : str, optional
        Unit of the responses, e.g. ``"(m/s^2)/m"``: the magnitude axis reads
        ``"<ylabel> [dB re 1 <unit>]"`` (``"<ylabel> [dB]"`` without it).
    axes : pair of matplotlib Axes, optional
    """
    if axes is None:
        _, axes = _new_axes(2)
    mag_ax, phase_ax = axes
    artists = []
    for label, h in responses.items():
        h = np.asarray(h)
        artists += mag_ax.semilogx(
            freq_hz, 20 * np.log10(np.maximum(np.abs(h), 1e-300)), label=label
        )
        artists += phase_ax.semilogx(freq_hz, np.degrees(np.unwrap(np.angle(h))), label=label)
    mag_ax.set_ylabel(f"{ylabel} [dB re 1 {unit}]" if unit else f"{ylabel} [dB]")
    phase_ax.set_ylabel("phase [deg]")
    phase_ax.set_xlabel("frequency [Hz]")
    if title:
        mag_ax.set_title(title)
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
    mag_ax.legend()
    return artists


_UNITS = {
    "acc_z": "m/s$^2$",
    "acc_pitch": "rad/s$^2$",
    "force": "kN",
    "stroke": "mm",
    "z": "mm",
    "pitch": "mrad",
    "irregularity": "mm",
    "front": "kN",
    "rear": "kN",
}
_SCALE = {"kN": 1e-3, "mm": 1e3, "mrad": 1e3}


def _unit(name: str) -> str:
    quantity = name.split(".", 1)[1] if "." in name else name
    return _UNITS.get(quantity, _UNITS.get(quantity.rsplit("_", 1)[-1], ""))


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
            unit = _unit(name)
            scale = _SCALE.get(unit, 1.0)
            artists += ax.plot(result.time, result[name] * scale, style, lw=1.2, label=label)
            ax.set_ylabel(f"{name} [{unit}]" if unit else name)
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
        Label -> keyword arguments of ``Axes.plot`` (``color``, ``ls``, ``lw`` ...).
    axes : sequence of matplotlib Axes, optional
        One per name.
    """
    if axes is None:
        _, axes = _new_axes(len(names), height=2.4)
    styles = styles or {}
    artists = []
    for label, result in results.items():
        style = {"lw": 1.2, **styles.get(label, {})}
        for ax, name in zip(axes, names, strict=True):
            unit = _unit(name)
            scale = _SCALE.get(unit, 1.0)
            artists += ax.plot(result.time, result[name] * scale, label=label, **style)
            ax.set_ylabel(f"{name} [{unit}]" if unit else name)
    for ax in axes:
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    axes[0].legend(loc="upper right", fontsize="small")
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
) -> list:
    """Best and mean cost of each GA generation (the paper's Fig. 11), log scale.

    The mean includes penalised (unstable) candidates; the axis stops at three decades above
    the best cost, so generations whose mean a penalty dominates leave the top edge.

    Parameters
    ----------
    history, mean_history : ndarray, shape (n_generations,)
        Best and mean cost after each generation (:class:`rrvctl.tuning.ga.GAResult`).
    ax : matplotlib Axes, optional
    title, unit : str
    """
    if ax is None:
        _, (ax,) = _new_axes(1, height=4.0)
    generations = np.arange(1, len(history) + 1)
    artists = ax.semilogy(generations, history, "-", color="C0", lw=1.6, label="best")
    artists += ax.semilogy(generations, mean_history, ".", color="C1", ms=4, label="mean")
    best_top = float(np.max(history))
    shown = mean_history[mean_history < 1e3 * best_top]  # penalised means leave the top edge
    top = 1.5 * max(best_top, float(np.max(shown)) if shown.size else best_top)
    ax.set_ylim(0.8 * float(np.min(history)), top)
    ax.set_xlabel("generation")
    ax.set_ylabel(f"cost CF [{unit}]" if unit else "cost CF")
    if title:
        ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="small")
    return artists


def plot_poles(
    poles: dict[str, np.ndarray],
    ax: Any = None,
    *,
    styles: dict[str, dict[str, Any]] | None = None,
    real_limits: tuple[float, float] | None = None,
    freq_limit: float | None = None,
) -> list:
    """Poles in the s-plane: real part [1/s] against imaginary part in Hz (upper half).

    Parameters
    ----------
    poles : dict of str to ndarray of complex
        Label -> poles [rad/s]; those with a negative imaginary part are left out.
    ax : matplotlib Axes, optional
    styles : dict of str to dict, optional
        Label -> keyword arguments of ``Axes.plot`` (``marker``, ``color`` ...).
    real_limits : (float, float), optional
        Range of the real axis [1/s].
    freq_limit : float, optional
        Top of the imaginary axis [Hz].
    """
    if ax is None:
        _, (ax,) = _new_axes(1, height=4.5)
    styles = styles or {}
    artists: list = [ax.axvline(0.0, color="0.3", lw=0.8)]
    for label, p in poles.items():
        p = np.asarray(p, dtype=complex)
        p = p[p.imag >= 0.0]
        style = {"ls": "none", "marker": "x", "ms": 6, **styles.get(label, {})}
        artists += ax.plot(p.real, p.imag / (2 * np.pi), label=label, **style)
    if real_limits is not None:
        ax.set_xlim(*real_limits)
    if freq_limit is not None:
        ax.set_ylim(0.0, freq_limit)
    ax.set_xlabel("real part [1/s]")
    ax.set_ylabel("imaginary part / 2$\\pi$ [Hz]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    return artists


def plot_frequency_magnitude(
    freq_hz: np.ndarray,
    responses: dict[str, np.ndarray],
    ax: Any = None,
    *,
    ylabel: str = "magnitude",
    points: dict[str, tuple[np.ndarray, np.ndarray]] | None = None,
    title: str = "",
) -> list:
    """Magnitude of complex frequency responses, log-log, with optional measured points.

    Parameters
    ----------
    freq_hz : ndarray
        [Hz]
    responses : dict of str to ndarray of complex
        Label -> response at ``freq_hz``.
    ax : matplotlib Axes, optional
    ylabel : str
        Label of the magnitude axis (with its unit).
    points : dict of str to (ndarray, ndarray), optional
        Label -> (frequencies [Hz], magnitudes), e.g. amplitudes of time-domain runs.
    title : str
    """
    if ax is None:
        _, (ax,) = _new_axes(1, height=4.0)
    artists: list = []
    for label, h in responses.items():
        artists += ax.loglog(freq_hz, np.abs(np.asarray(h)), lw=1.4, label=label)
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
    ax.legend(fontsize="small")
    return artists


def plot_speed_sweep_comparison(
    spectral: Any, montecarlo: Any, metric: str = "weighted_rms", ax: Any = None
) -> list:
    """A ride metric against speed: the spectral sweep as lines, Monte Carlo as error bars.

    Each controller keeps one colour in both; the error bars are +- one standard deviation
    over the seeds.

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
        artists += ax.semilogy(
            spectral.speeds, lines[i], "-", color=f"C{i}", lw=1.4, label=f"{label}, spectral"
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
