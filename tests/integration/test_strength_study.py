"""The strength vs stability study (paper section 3.2, figures 11-13; slow, ``-m slow``):
both sweeps run through ``cosim.studies.strength.run_study`` (Dask, 2 workers), and the
paper's claim is checked where the rides measure it: a weaker rider oscillates more
after the turn-in. Rides that end early (a fall, status ``terminated``; a diverged FMU,
``failed``) are at the weak end only, their end time is the run's, and they take no
part in the comparisons (docs/studies.md, "Strength vs stability")."""

from __future__ import annotations

import json
import math

import pytest

from cosim.studies import strength

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def study(project_fmus, tmp_path_factory):
    for name in ("motorcycle", "rider_body", "rider_controller", "road_sensor"):
        project_fmus(name)
    out = tmp_path_factory.mktemp("strength")
    table = strength.run_study(out / "study", out / "sweeps", workers=2)
    return table, out


def rows(table, ride):
    return {r["strength"]: r for _, r in table[table["ride"] == ride].iterrows()}


def test_every_case_and_its_outputs(study):
    table, out = study
    assert sorted(table["strength"].unique()) == list(strength.STRENGTHS)
    assert len(table) == len(strength.RIDES) * len(strength.STRENGTHS)
    for name in ("fig11_roll.png", "fig12_steer.png", "fig13_lateral_offset.png",
                 "strength.csv", "strength.md"):
        assert (out / "study" / name).stat().st_size > 0


@pytest.mark.parametrize("ride", [r.name for r in strength.RIDES])
def test_early_ends_are_the_weakest_and_end_when_the_run_did(study, ride):
    """Every rider from strength 1 on rides to the end; a ride that ends early is weaker
    than every one that rides; its end time is the run's own (run.json)."""
    table, out = study
    by = rows(table, ride)
    for s in strength.STRENGTHS:
        if s >= 1.0:
            assert by[s]["status"] == "ok", (s, by[s]["reason"])
    ended = [s for s in strength.STRENGTHS if by[s]["status"] != "ok"]
    riding = [s for s in strength.STRENGTHS if by[s]["status"] == "ok"]
    assert not ended or max(ended) < min(riding)
    config = next(r.config for r in strength.RIDES if r.name == ride)
    for case, s in enumerate(strength.STRENGTHS):
        if by[s]["status"] == "terminated":
            meta = json.loads((out / "sweeps" / config.stem / "cases" / f"{case:03d}"
                               / "run.json").read_text())
            assert by[s]["ended_s"] == pytest.approx(meta["terminated_time"], abs=0.011)
            assert math.isnan(by[s]["roll_osc_deg"])


def test_weaker_rider_oscillates_more(study):
    """Figures 11-12's claim on the circuit, where it holds: the weakest rider (strength
    0.5) overshoots more into the turn, oscillates more in roll after the turn-in
    (about the 1.5 s moving mean, and in what is left in the last 5 s) and decays
    slower than every rider from strength 1 on. Measured (docs/studies.md): first peak
    2.53 against 1.93-1.96 deg, 0.48 against 0.35-0.40 deg, left 0.19 against
    0.06-0.09 deg, decay 0.38 against 0.49-0.56 1/s. In the crossover (figure 13) the
    roll loop's rate damping of the torque rides leaves no such trend (the weak rider
    0.25 deg against 0.31-0.32 deg; not asserted)."""
    table, _ = study
    by = rows(table, "circuit")
    weak = by[min(strength.STRENGTHS)]
    assert weak["status"] == "ok", weak["reason"]
    for s in (s for s in strength.STRENGTHS if s >= 1.0):
        strong = by[s]
        assert weak["roll_first_peak_deg"] > strong["roll_first_peak_deg"], s
        assert weak["roll_osc_deg"] > strong["roll_osc_deg"], s
        assert weak["roll_late_deg"] > strong["roll_late_deg"], s
        assert weak["roll_decay_rate"] < strong["roll_decay_rate"], s
