"""The result of a time-domain simulation."""

from __future__ import annotations

import csv
import io
import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._io import atomic_path, check_input_file
from .._validation import entry

__all__ = ["SimulationResult"]


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Time histories of one run, with contact-loss intervals and provenance.

    Attributes
    ----------
    time : ndarray, shape (n,)
        Recorded times [s] (every ``record_every`` steps).
    signals : dict of str to ndarray
        Named signals (``carbody.acc_z`` [m/s^2], ``contact1.force`` total contact force [N],
        ``secondary1.stroke`` [m], ``actuator.front`` [N] ...), deviations from the static
        equilibrium except the contact forces.
    peak : dict of str to float
        ``max |signal|`` over every time step, recorded or not.
    rms : dict of str to float
        Root mean square over every time step.
    contact_loss : list of list of (float, float)
        Per wheel, the intervals [s] spent out of contact.
    contact_loss_s : list of float
        Per wheel, the total time out of contact [s].
    success : bool
    message : str
    provenance : dict
        Preset, excitation, seed, speed, integrator, step, contact law, controller, version.
    """

    time: NDArray[np.float64]
    signals: dict[str, NDArray[np.float64]]
    peak: dict[str, float]
    rms: dict[str, float]
    contact_loss: list[list[tuple[float, float]]]
    contact_loss_s: list[float]
    success: bool
    message: str
    provenance: dict[str, Any] = field(default_factory=dict)

    def __getitem__(self, name: str) -> NDArray[np.float64]:
        return entry(self.signals, name, "signal")

    @property
    def signal_names(self) -> list[str]:
        """Names of the recorded signals."""
        return list(self.signals)

    def summary(self, names: list[str] | None = None) -> dict[str, Any]:
        """JSON-friendly ``{"peak", "rms", ...}`` over ``names`` (default all)."""
        names = list(self.signals) if names is None else names
        out: dict[str, Any] = {
            "peak": {n: self.peak[n] for n in names},
            "rms": {n: self.rms[n] for n in names},
            "success": self.success,
            "message": self.message,
        }
        if self.provenance.get("contact") == "nonlinear":
            out["contact_loss_s"] = list(self.contact_loss_s)
        return out

    def to_npz(self, path: str | os.PathLike) -> Path:
        """Write time, signals and provenance (as JSON text) to a ``.npz`` file."""
        path = Path(path)
        arrays = {"time": self.time, **{f"signal:{k}": v for k, v in self.signals.items()}}
        meta = json.dumps(
            {
                "provenance": self.provenance,
                "success": self.success,
                "message": self.message,
                "contact_loss": self.contact_loss,
                "contact_loss_s": self.contact_loss_s,
                "peak": self.peak,
                "rms": self.rms,
            }
        )
        # Through a handle, so that numpy writes ``path`` as named (no ``.npz`` appended).
        with atomic_path(path) as tmp, open(tmp, "wb") as handle:
            np.savez_compressed(handle, meta=np.array(meta), **arrays)
        return path

    @classmethod
    def from_npz(cls, path: str | os.PathLike) -> SimulationResult:
        """Read a result written by :meth:`to_npz` (a regular file: a FIFO is refused)."""
        check_input_file(path, what="result file")
        with np.load(path, allow_pickle=False) as data:
            meta = json.loads(str(data["meta"]))
            signals = {k.split(":", 1)[1]: data[k] for k in data.files if k.startswith("signal:")}
            time = data["time"]
        return cls(
            time=time,
            signals=signals,
            peak=meta["peak"],
            rms=meta["rms"],
            contact_loss=[[tuple(i) for i in w] for w in meta["contact_loss"]],
            contact_loss_s=meta["contact_loss_s"],
            success=meta["success"],
            message=meta["message"],
            provenance=meta["provenance"],
        )

    def to_csv(self, path: str | os.PathLike) -> Path:
        """Write time and signals as CSV columns (``time`` first, units in the header)."""
        path = Path(path)
        buffer = io.StringIO()
        writer = csv.writer(buffer)
        writer.writerow(["time", *self.signals])
        columns = np.column_stack([self.time, *self.signals.values()])
        writer.writerows(columns.tolist())
        with atomic_path(path) as tmp, open(tmp, "w", newline="") as handle:
            handle.write(f"# rrvctl simulation; provenance: {json.dumps(self.provenance)}\n")
            handle.write(buffer.getvalue())
        return path

    def plot(self, names: list[str] | None = None, *, axes=None, label: str | None = None):
        """Time histories; see :func:`rrvctl.plots.plot_time_histories`."""
        from ..plots import plot_time_histories

        return plot_time_histories(
            {label or self.provenance.get("contact", ""): self}, names, axes=axes
        )
