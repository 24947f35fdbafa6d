"""``rrvctl receptance``: direct receptance of the track alone."""

from __future__ import annotations

import argparse

import numpy as np

from .. import limits
from ..presets import is_track_file, load_track, preset_name, track_file
from ._options import (
    Payload,
    Result,
    _check_frequencies,
    add_frequencies,
    add_json,
    add_plot,
    add_preset,
    add_sleepers,
    named_as_options,
)


def configure_receptance(p: argparse.ArgumentParser) -> None:
    add_preset(p, what="track (or vehicle, for the track it names)")
    add_sleepers(p)
    add_json(p)
    p.add_argument(
        "--at",
        choices=("sleeper", "midspan"),
        default="sleeper",
        help="rail-top point near the track centre: over a sleeper or midway between two "
        "(default sleeper)",
    )
    add_frequencies(p, fmin=5.0, fmax=3000.0, n=400)
    add_plot(p)


def run_receptance(args: argparse.Namespace) -> Result:
    import dataclasses

    from ..frequency import receptance

    freq = _check_frequencies(args)
    # the track alone: a track file, or the track a vehicle preset names
    source = args.track_preset or args.preset
    with named_as_options({"preset": "--track-preset" if args.track_preset else "--preset"}):
        track = load_track(source)
    with named_as_options({"track.n_sleepers": "--sleepers"} if args.sleepers is not None else {}):
        if args.sleepers is not None:
            track = dataclasses.replace(track, n_sleepers=args.sleepers)
        limits.check_model_size(track)
    result = receptance(track, freq, at=args.at)
    if args.plot:
        from ..plots import plot_receptance, save_figure

        artists = plot_receptance(result)
        save_figure(artists[0].figure, args.plot)
    payload = {
        "preset": preset_name(source),
        "track_preset": preset_name(str(track_file(source))),
        **result.as_dict(),
    }
    whose = "" if is_track_file(source) else "the track of "

    def text(p: Payload) -> str:
        mag = np.asarray(p["magnitude_m_per_n"])
        peak = int(np.argmax(mag))
        return (
            f"{whose}{p['preset']}: receptance at {p['at']} (x = {p['position_m']:.2f} m)\n"
            f"static stiffness {p['static_stiffness_n_per_m'] / 1e6:.2f} MN/m; largest "
            f"receptance {mag[peak]:.3e} m/N at {p['freq_hz'][peak]:.1f} Hz\n"
        )

    return payload, text
