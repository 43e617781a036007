"""A jump measured from a run's results (docs/road_and_control.md, "Jumping").

From the sampled outputs of a ride over a take-off ramp (``configs/jump.yaml``):

- flight phases: the samples with both tyre normal loads zero
  (``motorcycle.tyre_front.F_z``, ``tyre_rear.F_z``, N); take-off is the first airborne
  sample, touch-down the first sample after it with a load (both to within one
  communication step);
- the centre of mass of motorcycle and rider, ``M z_c = m_m z_m + m_r z_r`` (m, world),
  from the motorcycle's ``com_*`` outputs and the rider body's ``com_*``, and its
  ballistic flight: z_c(t) = z0 + v_z0 (t - t0) - g (t - t0)^2 / 2 between take-off and
  touch-down, and the closed-form time to fall to a height dz below (above) the
  take-off, T = (v_z0 + sqrt(v_z0^2 - 2 g dz)) / g;
- the rider back on the saddle: the first instant after touch-down from which the seat
  force (``rider.saddle.F_z``, the rider's force on the motorcycle, world z, negative
  while seated) stays non-zero to the end of the run;
- suspension travel (``motorcycle.travel_*``, m, compression positive) against its
  stops: below ``travel_max`` (bump stop) and, in the air, resting on the top-out stop
  at s = -preload / (k + k_stop) (the spring and the stop in balance, no weight acts in
  free fall).

``python -m cosim.analysis.jump RUN_DIR FIGURE`` draws the jump's figure from a run's
``results.parquet``.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["Flight", "ballistic_time", "flights", "plot_jump", "seat_regained",
           "system_com", "topout_travel"]

G = 9.81  # m/s^2


@dataclass(frozen=True)
class Flight:
    """Both wheels off the road from ``take_off`` to ``touch_down`` (s, sample times)."""

    take_off: float
    touch_down: float
    i_take_off: int  #: index of the first airborne sample
    i_touch_down: int  #: index of the first sample with a load after it

    @property
    def duration(self) -> float:
        """s, to within one sample step."""
        return self.touch_down - self.take_off


def flights(t: np.ndarray, f_front: np.ndarray, f_rear: np.ndarray) -> list[Flight]:
    """The phases with both tyre normal loads (N) zero, in time order; a flight still
    going at the last sample is left out."""
    air = (np.asarray(f_front) <= 0.0) & (np.asarray(f_rear) <= 0.0)
    out = []
    i, n = 0, len(air)
    while i < n:
        if air[i]:
            j = i
            while j < n and air[j]:
                j += 1
            if j < n:
                out.append(Flight(float(t[i]), float(t[j]), i, j))
            i = j
        else:
            i += 1
    return out


def ballistic_time(vz0: float, dz: float, g: float = G) -> float:
    """s: time for a projectile launched with vertical velocity ``vz0`` (m/s, up
    positive) to reach ``dz`` (m) relative to its launch height on the way down:
    (vz0 + sqrt(vz0^2 - 2 g dz)) / g. Raises ValueError if it never gets that high."""
    disc = vz0 * vz0 - 2.0 * g * dz
    if disc < 0.0:
        raise ValueError(f"a launch at {vz0} m/s never reaches {dz} m")
    return (vz0 + math.sqrt(disc)) / g


def system_com(m_a: float, c_a: np.ndarray, m_b: float, c_b: np.ndarray) -> np.ndarray:
    """Centre of mass (m) of two bodies of masses ``m_a``, ``m_b`` (kg) at ``c_a``, ``c_b``."""
    return (m_a * np.asarray(c_a) + m_b * np.asarray(c_b)) / (m_a + m_b)


def seat_regained(t: np.ndarray, seat_force: np.ndarray, after: float) -> float | None:
    """s: the first sample time >= ``after`` from which ``seat_force`` (N) stays non-zero
    to the end (None if it is zero at the last sample)."""
    t = np.asarray(t)
    off = np.flatnonzero((np.asarray(seat_force) == 0.0) & (t >= after))
    if off.size == 0:
        return float(t[np.searchsorted(t, after)])
    if off[-1] == len(t) - 1:
        return None
    return float(t[off[-1] + 1])


def topout_travel(preload: float, k: float, k_stop: float) -> float:
    """m: a suspension's travel (compression positive) resting on its top-out stop with
    no load (free fall): -preload / (k + k_stop)."""
    return -preload / (k + k_stop)


def plot_jump(data, path: str | Path, lip: float | None = None,
              stops: tuple[float, float] | None = None) -> None:
    """The jump's figure from a run's results (a pandas DataFrame of ``configs/jump.yaml``'s
    outputs): road and centre-of-mass heights, tyre loads, seat force, suspension
    travels against time, the flight shaded. ``lip`` (m): the lip's arc length, in the
    title; ``stops`` (m): the front and rear travel_max, drawn."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = data["time"].to_numpy()
    ff = data["motorcycle.tyre_front.F_z"].to_numpy()
    fr = data["motorcycle.tyre_rear.F_z"].to_numpy()
    fl = flights(t, ff, fr)
    win = (t > (fl[0].take_off - 1.0 if fl else t[0])) & (t < (fl[0].touch_down + 1.5
                                                           if fl else t[-1]))
    fig, ax = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    tw = t[win]
    ax[0].plot(tw, data["road.road_rear.z"][win], "k-", lw=0.8, label="road at rear contact")
    ax[0].plot(tw, data["rider.com_z"][win], label="rider CoM")
    ax[0].plot(tw, data["motorcycle.com_z"][win], label="motorcycle CoM")
    ax[0].set_ylabel("height z (m)")
    ax[1].plot(tw, ff[win] / 1e3, label="front")
    ax[1].plot(tw, fr[win] / 1e3, label="rear")
    ax[1].set_ylabel("tyre normal load (kN)")
    ax[2].plot(tw, -data["rider.saddle.F_z"][win] / 1e3, color="C2")
    ax[2].set_ylabel("seat force (kN)")
    ax[3].plot(tw, data["motorcycle.travel_front"][win] * 1e3, label="front (along fork)")
    ax[3].plot(tw, data["motorcycle.travel_rear"][win] * 1e3, label="rear (at wheel)")
    if stops is not None:
        for k, s in enumerate(stops):
            ax[3].axhline(s * 1e3, color=f"C{k}", ls="--", lw=0.8)
        ax[3].axhline(0.0, color="k", ls="--", lw=0.8)
    ax[3].set_ylabel("suspension travel (mm)\n(stops dashed)")
    ax[3].set_xlabel("time (s)")
    for a in ax:
        for f in fl:
            a.axvspan(f.take_off, f.touch_down, color="0.85", zorder=0)
        a.grid(alpha=0.3)
    for a in (ax[0], ax[1], ax[3]):
        a.legend(fontsize=8, loc="upper right")
    title = "jump: both wheels off shaded"
    if fl:
        title += f" ({fl[0].duration:.2f} s)"
    if lip is not None:
        title += f", lip at s = {lip:g} m"
    ax[0].set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m cosim.analysis.jump RUN_DIR FIGURE [LIP_S]``."""
    import pandas as pd

    args = list(sys.argv[1:] if argv is None else argv)
    if len(args) not in (2, 3):
        print("usage: python -m cosim.analysis.jump RUN_DIR FIGURE [LIP_S]", file=sys.stderr)
        return 2
    from cosim.models.motorcycle.params import load_parameters

    data = pd.read_parquet(Path(args[0]) / "results.parquet")
    p = load_parameters("sport_touring")  # the parameter set of configs/jump.yaml
    plot_jump(data, args[1], float(args[2]) if len(args) == 3 else None,
              (p.front_suspension.travel_max, p.rear_suspension.travel_max))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
