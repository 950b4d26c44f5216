"""The compare / sensitivity / uncertainty commands: JSON shape, bad input exit code."""
import json

import pytest

from snowwheel.cli.main import main


def run(capsys, argv):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def run_ok(capsys, argv):
    main(argv)
    return capsys.readouterr().out


def test_compare_json(capsys):
    d = json.loads(run_ok(capsys, ["compare", "--snow", "M1", "--depth", "0.15", "--measured-sinkage", "0.12",
                                   "--measured-mr", "0.15", "--format", "json"]))
    assert [m["name"] for m in d["models"]] == ["snowwheel", "crrel", "bekker-wong"]
    crrel = d["models"][1]
    assert crrel["sinkage_m"] == pytest.approx(0.081)
    assert crrel["sinkage_error_pct"] == pytest.approx(-32.5)
    assert crrel["motion_resistance_coefficient"] is None and crrel["mr_error_pct"] is None


def test_compare_csv_and_bekker_log_law(capsys, tmp_path):
    out = tmp_path / "c.csv"
    run_ok(capsys, ["compare", "--snow", "M6", "--bekker-set", "wong-log", "--format", "csv", "--output", str(out)])
    lines = out.read_text().splitlines()
    assert lines[0].startswith("name,sinkage_m,motion_resistance_coefficient")
    assert len(lines) == 4
    # the bekker-wong row is Wong's log law of Eq. 30 (the dissertation's M6 plates), not the default US set
    import csv

    from snowwheel import resolve_snow, resolve_tyre
    from snowwheel.peers.bekker_wong import bekker_wong_predict
    m6, tyre = resolve_snow("M6"), resolve_tyre("trelleborg-4.00-8")
    row = next(r for r in csv.DictReader(lines) if r["name"] == "bekker-wong")
    log = bekker_wong_predict(snow=m6, tyre=tyre, load=1300.0, depth=0.15, law="wong-log")
    us = bekker_wong_predict(snow=m6, tyre=tyre, load=1300.0, depth=0.15, law="us")
    assert float(row["sinkage_m"]) == pytest.approx(log.sinkage, rel=1e-9)
    assert abs(log.sinkage - us.sinkage) > 0.05 * log.sinkage   # the two laws differ: the option is read


@pytest.mark.parametrize("argv", [["compare", "--snow", "M9"], ["compare", "--snow", "M1", "--depth", "-1"],
                                  ["compare", "--snow", "M1", "--bekker-set", "moon"],
                                  ["sensitivity", "--snow", "M1", "--method", "morris"],
                                  ["uncertainty", "--snow", "M1", "--format", "xml"]])
def test_bad_input_is_one_line_exit_2(capsys, argv):
    code, _, err = run(capsys, argv)
    assert code == 2
    assert err.startswith("snowwheel: error:") and err.count("\n") == 1


def test_sensitivity_oat_json_and_tornado_files(capsys, tmp_path):
    d = json.loads(run_ok(capsys, ["sensitivity", "--snow", "M1", "--depth", "0.15", "--step", "0.05",
                                   "--format", "json", "--plot", str(tmp_path / "tornado.png")]))
    assert len(d["rows"]) == 14
    assert {r["parameter"] for r in d["rows"]} >= {"compressive_strength", "tyre_width", "tyre_deflection"}
    assert sorted({r["change"] for r in d["rows"]}) == [-0.05, 0.05]
    assert all(k in d["rows"][0] for k in ("sinkage_change_pct", "mr_change_pct"))
    assert (tmp_path / "tornado-sinkage.png").stat().st_size > 1000
    assert (tmp_path / "tornado-mu_r.png").stat().st_size > 1000


def test_sensitivity_sobol_and_uncertainty_small(capsys):
    d = json.loads(run_ok(capsys, ["sensitivity", "--snow", "M6", "--method", "sobol", "--samples", "4",
                                   "--no-second-order", "--no-progress", "--format", "json"]))
    assert d["evaluations"] == 4 * 9 and set(d["indices"]) == {"sinkage", "mu_r"}
    u = json.loads(run_ok(capsys, ["uncertainty", "--snow", "M1", "--passes", "2", "--samples", "6",
                                   "--no-progress", "--format", "json"]))
    assert u["successes"] + sum(u["failures"].values()) == 6
    assert {(r["pass_number"], r["output"]) for r in u["rows"]} == {(p, o) for p in (1, 2)
                                                                    for o in ("sinkage", "mu_r", "slip")}
