"""Simulator and geometry study from Python against the program's files and tables."""

import csv
import json

import numpy as np
import pytest

import usbl
from conftest import SOURCE_DIR, run_program


def test_simulate_matches_usbl_simulate(program, tmp_path):
    scenario = SOURCE_DIR / "samples" / "sample_scenario.yaml"
    code, stderr = run_program(program, "simulate", "--scenario", scenario, "--out", tmp_path)
    assert code == 0, stderr
    survey = usbl.simulate(scenario)
    samples, rate_hz = usbl.read_recording(tmp_path / "recording.wav")
    assert rate_hz == survey["sample_rate_hz"]
    assert survey["recording"].shape == samples.shape
    # The file is PCM16: the array is the signal before it is quantised to steps of 1/32768,
    # so they differ by less than one step (the writer does not round to nearest).
    assert np.max(np.abs(survey["recording"] - samples)) <= 1.0 / 32768 + 1e-9
    # nav.csv states times to 1 ns, positions to 0.1 mm and angles to 1e-6 deg.
    tolerance = {"time_s": 0.5e-9, "heading_deg": 0.5e-6, "pitch_deg": 0.5e-6, "roll_deg": 0.5e-6}
    nav = usbl.read_navigation(tmp_path / "nav.csv")
    for column, values in nav.items():
        atol = tolerance.get(column, 0.5e-4) + 1e-12
        assert np.allclose(survey["navigation"][column], values, rtol=0.0, atol=atol), column
    with open(tmp_path / "truth.csv", newline="") as f:
        truth = list(csv.DictReader(f))
    assert len(truth) == len(survey["truth"]["ping"])
    for i, row in enumerate(truth):
        assert float(row["t_rx_s"]) == pytest.approx(survey["truth"]["t_rx_s"][i], abs=0.5e-9 + 1e-15)
        assert row["transponder"] == survey["truth"]["transponder"][i]
    angles = json.loads((tmp_path / "truth.json").read_text())
    assert survey["config"].installation_angles_deg == {"heading_deg": 0.0, "pitch_deg": 0.0, "roll_deg": 0.0}
    assert survey["installation_angles_deg"]["heading_deg"] == pytest.approx(2.0)
    assert angles  # written by the program


def test_bad_scenario_raises_the_programs_message(program, tmp_path):
    text = (SOURCE_DIR / "samples" / "sample_scenario.yaml").read_text().replace("radius_m: 45.0", "radius_m: -3")
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    with pytest.raises(ValueError) as raised:
        usbl.simulate(bad)
    code, stderr = run_program(program, "simulate", "--scenario", bad, "--out", tmp_path / "out")
    assert code == 1
    assert str(raised.value) in stderr
    assert "track.radius_m" in str(raised.value)


def csv_number(value):
    """A number as `usbl geometry` writes its CSV tables: 10 significant digits, empty when not finite."""
    return f"{value:.10g}" if np.isfinite(value) else ""


def test_geometry_study_tables_match_the_program(program, tmp_path):
    # The documented study on a 5 dB SNR grid instead of 1 dB: the same candidates, targets and
    # columns, each cell compared, at a quarter of the analyses (the program's and the binding's
    # analyses are this test's time).
    text = (SOURCE_DIR / "docs" / "geometry" / "paper_array.yaml").read_text()
    assert "snr_db: {min: 5, max: 40, step: 1}" in text
    design = tmp_path / "paper_array_5db.yaml"
    design.write_text(text.replace("snr_db: {min: 5, max: 40, step: 1}", "snr_db: {min: 5, max: 40, step: 5}"))
    code, stderr = run_program(program, "geometry", "--design", design, "--no-monte-carlo", "--out", tmp_path)
    assert code == 0, stderr
    study = usbl.geometry_study(design, monte_carlo=False)
    renames = {"p_wrong_cycle": "wrong_cycle_best", "p_reported_wrong": "wrong_cycle", "p_unresolved": "unresolved"}
    by_name = {(c["array_name"], c["reply_name"]): c for c in study["candidates"]}
    with open(tmp_path / "analytic.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(study["candidates"]) * len(study["targets"]["depth_m"]) * len(study["snr_db"])
    counts = {}
    for row in rows:
        key = (row["array"], row["reply"], int(row["target"]))
        k = counts.setdefault(key, 0)
        counts[key] += 1
        table = by_name[key[:2]]["analytic"]
        for column, text in row.items():
            if column in ("array", "reply", "target"):
                continue
            assert csv_number(table[renames.get(column, column)][key[2], k]) == text, f"{key} snr {k} {column}"
    recommended = study["candidates"][study["recommended"]]
    with open(tmp_path / "summary.csv", newline="") as f:
        chosen = {(r["array"], r["reply"]) for r in csv.DictReader(f) if r["recommended"] == "1"}
    assert chosen == {(recommended["array_name"], recommended["reply_name"])}


def test_bad_design_raises_the_programs_message(program, tmp_path):
    text = (SOURCE_DIR / "docs" / "geometry" / "paper_array.yaml").read_text().replace("[0.1, 0.3]", "[0.1, -0.3]")
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    with pytest.raises(ValueError) as raised:
        usbl.geometry_study(bad)
    code, stderr = run_program(program, "geometry", "--design", bad, "--no-monte-carlo", "--out", tmp_path / "out")
    assert code != 0
    assert str(raised.value) in stderr
