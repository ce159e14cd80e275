"""The fidelity report's stability ratios and targets on two small stores whose repetitions
differ in known ways: ratios are exact where the twin's deviations are the real ones scaled."""

import csv
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from rocs.cli import app
from rocs.evaluation.fidelity import write_fidelity_report
from rocs.evaluation.fidelity_criteria import ZERO_VARIANCE, _correlation_criterion
from rocs.evaluation.samples import COLUMNS
from rocs.synthetic import generate_values, write_rocs_layout

CLASSES = ["ball", "box", "cup"]
REPS = 4


def _scaled(rows: dict, factor: float) -> dict:
    """Every instance's repetitions moved towards their mean by ``factor`` (variance x factor²)."""
    out = dict(rows)
    for inst in {i for i, _ in rows}:
        keys = [k for k in rows if k[0] == inst]
        mean = np.mean([rows[k] for k in keys], axis=0)
        for k in keys:
            out[k] = [float(m + factor * (v - m)) for v, m in zip(rows[k], mean)]
    return out


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("fidelity")
    real = generate_values(CLASSES, instances=3, repetitions=REPS, seed=5)
    # The real balls' flatness never varies (the paper prints 0 there).
    for key in [k for k in real["flatness"] if k[0].startswith("ball_")]:
        real["flatness"][key] = list(real["flatness"][(key[0], 1)])
    twin = {p: dict(rows) for p, rows in real.items()}
    twin["rigidity"] = _scaled(real["rigidity"], 0.5)  # variance x 0.25 everywhere
    twin["roughness"] = _scaled(real["roughness"], 0.8)  # x 0.64
    # The twin's balls vary where the real ones do not: variance 3.3e-5 > 1e-5.
    for (inst, rep) in [k for k in twin["flatness"] if k[0].startswith("ball_")]:
        twin["flatness"][(inst, rep)] = [real["flatness"][(inst, rep)][0] + (0.005 if rep % 2 else -0.005)]
    # The twin's boxes were never measured hollow: no variance (NaN).
    twin["hollowness"] = {k: v for k, v in twin["hollowness"].items() if not k[0].startswith("box_")}
    for name, data in (("twin", twin), ("real", real)):
        src = write_rocs_layout(tmp / f"csv_{name}", data)
        result = CliRunner().invoke(app, ["import-rocs", str(src), str(tmp / name)])
        assert result.exit_code == 0, result.output
    return tmp, write_fidelity_report(tmp / "twin", tmp / "real", tmp / "fid")


def test_stability_ratios_are_twin_over_real(report):
    tmp, _ = report
    rows = {r["class"]: r for r in csv.DictReader((tmp / "fid" / "fidelity_stability_ratio.csv").open())}
    assert list(rows) == [*CLASSES, "prop_mean"]
    assert list(rows["ball"])[1:] == list(COLUMNS)
    for cls in [*CLASSES, "prop_mean"]:
        assert float(rows[cls]["rigidity"]) == pytest.approx(0.25, rel=1e-9)
        assert float(rows[cls]["roughness"]) == pytest.approx(0.64, rel=1e-9)
        assert float(rows[cls]["size_height"]) == pytest.approx(1.0, rel=1e-9)
    assert rows["ball"]["flatness"] == ""  # the real variance is 0: no ratio
    assert rows["box"]["hollowness"] == ""  # the twin has no variance
    assert float(rows["box"]["flatness"]) == pytest.approx(1.0, rel=1e-9)


def test_criteria_pass_and_fail_with_their_numbers(report):
    _, rep = report
    by_name = {c.name: c for c in rep.criteria}
    rigid = by_name["stability prop_mean rigidity"]
    assert not rigid.passed and rigid.measured == pytest.approx(0.25, rel=1e-9)
    assert by_name["stability prop_mean roughness"].passed and by_name["stability prop_mean roughness"].measured == pytest.approx(0.64, rel=1e-9)
    # 24 cells; failing: rigidity x 3 (ratio 0.25), the balls' flatness (real 0, twin 3.3e-5), the boxes' hollowness (NaN).
    cells = by_name["stability cells"]
    assert cells.measured == pytest.approx(19 / 24) and cells.passed
    # The balls' flatness and a class whose largest dimension is always the same (1 after normalising).
    zeros = [(c, col) for c in CLASSES for col in COLUMNS if rep.stability["real"].cell(c, col) == 0]
    assert ("ball", "flatness") in zeros and len(zeros) == 2
    assert cells.detail.startswith("19 of 24 class x column cells") and "2 real cells are 0" in cells.detail
    # The per-instance means are the same on both sides, but hollowness has no boxes in the
    # twin: its pairs are over 6 instances there, and 5 of them move by more than 0.15.
    corr = by_name["correlations"]
    assert corr.measured == 23 and not corr.passed
    assert corr.detail.startswith("23 of 28 pairs within 0.15; furthest: ") and corr.detail.count("hollowness") == 4
    assert sum(abs(rt - rr) <= 1e-12 for a, b, rt, rr in rep.sign_pairs if "hollowness" not in (a, b)) == 21
    kb = [c for c in rep.criteria if c.name.startswith("kb agreement ")]
    assert kb and all(c.measured == rep.kb_agreement[c.name.split()[-1]] for c in kb)


def test_a_zero_real_variance_holds_the_twin_to_the_bound(report):
    _, rep = report
    twin, real = rep.stability["twin"], rep.stability["real"]
    assert real.cell("ball", "flatness") == 0.0
    assert twin.cell("ball", "flatness") > ZERO_VARIANCE  # so the cell above failed
    assert math.isnan(twin.cell("box", "hollowness"))


def test_the_report_shows_the_targets_and_draws_the_stability_figure(report):
    tmp, rep = report
    png = tmp / "fid" / "figures" / "fidelity_stability.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png in rep.paths
    md = (tmp / "fid" / "fidelity.md").read_text()
    assert "## Targets" in md and "figures/fidelity_stability.png" in md
    table = {r["criterion"]: r for r in csv.DictReader((tmp / "fid" / "fidelity_criteria.csv").open())}
    assert table["stability prop_mean rigidity"]["passed"] == "FAIL" and table["stability cells"]["passed"] == "pass"


def test_correlation_pairs_without_r_on_one_side_fail():
    pairs = [("a", "b", 0.5, 0.6)] * 23 + [("a", "c", math.nan, math.nan), ("a", "d", 0.1, math.nan)] + [("b", "c", 0.9, 0.1)] * 3
    c = _correlation_criterion(pairs)
    assert c.measured == 24 and c.passed  # 23 close + both without r
    assert "a/d +0.10 vs +nan" in c.detail
    assert not _correlation_criterion(pairs[:22] + pairs[23:] + [("b", "c", 0.9, 0.1)]).passed


def test_tied_dominant_qualities_are_listed_as_the_holds_count_them(report):
    from collections import Counter

    from rocs.config import KnowledgeConfig
    from rocs.knowledge.generation import generate, instance_values
    from rocs.store import Store

    tmp, result = report
    expected = set()
    for kb in ("twin", "real"):
        with Store(tmp / kb) as store:
            classes, tables = instance_values(store, KnowledgeConfig().aggregation)
        _, holds, _ = generate(classes, tables, KnowledgeConfig())
        for prop in result.kb_agreement:
            for cls in set(classes.values()):
                counts = Counter(holds[i][prop] for i, c in classes.items() if c == cls and prop in holds[i])
                if not counts:
                    continue  # no instance of the class measured the property (the twin's boxes: hollowness)
                top = max(counts.values())
                tied = tuple(sorted(q for q, n in counts.items() if n == top))
                if len(tied) > 1:
                    expected.add((prop, cls, kb, tied))
    listed = {(p, c, kb, tuple(sorted(q))) for p, rows in result.kb_ties.items() for c, kb, q in rows}
    assert listed == expected and listed  # three instances a class: some split 1/1/1
    with (tmp / "fid" / "fidelity_kb_ties.csv").open() as fh:
        assert {(r["property"], r["class"], r["kb"], tuple(sorted(r["tied_qualities"].split()))) for r in csv.DictReader(fh)} == listed
