"""The report's headline labels: an identified Kv factor is compared with a true value only when it has one."""

from __future__ import annotations

from hea.report import headline_rows


def _labels(mismatch: dict) -> dict:
    rows = headline_rows({"control": {"chirp-mismatch": mismatch}})
    return {label: value for _, label, value in rows}


BASE = {"identified_factor_hp": 1.0571, "identified_factor_lp": 1.5468, "true_factor_hp": 1.08, "true_factor_lp": 1.58}


def test_a_design_fed_plant_gets_no_true_value():
    # the pipeline's case: the design's nonlinear p(V) is unknown to the identifier (effective factors)
    labels = _labels({**BASE, "identifier_model_is_plant": False})
    assert labels == {
        "identified Kv_HP factor (effective, for the controller's linear p(V): no true value to compare)": "1.057",
        "identified Kv_LP factor (effective, for the controller's linear p(V): no true value to compare)": "1.547",
    }
    assert not any("true 1." in label or "1.08" in label or "1.58" in label for label in labels)


def test_the_plants_own_pv_has_the_injected_factors_as_reference():
    labels = _labels({**BASE, "identified_factor_hp": 1.0799, "identifier_model_is_plant": True})
    assert labels["identified Kv_HP factor (injected 1.08; identified on the plant's own p(V))"] == "1.08"
    assert "identified Kv_LP factor (injected 1.58; identified on the plant's own p(V))" in labels


def test_a_summary_that_does_not_say_gets_no_reference():
    labels = _labels(BASE)
    assert set(labels) == {"identified Kv_HP factor", "identified Kv_LP factor"}
