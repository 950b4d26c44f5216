"""`snowwheel plot …` and `snowwheel report`: files written, errors as one line with exit 2."""
from __future__ import annotations

import base64
import re

import pytest

import snowwheel as sw
from snowwheel.cli.main import main
from snowwheel.report import Case, build_report, load_scenario


def run(argv, capsys):
    with pytest.raises(SystemExit) as ex:
        main(argv)
        raise SystemExit(0)
    out = capsys.readouterr()
    return ex.value.code, out.out, out.err


def test_plot_contact_svg(tmp_path, capsys):
    out = tmp_path / "contact.svg"
    code, stdout, _ = run(["plot", "contact", "--snow", "M1", "--depth", "0.15", "--pass", "1", "-o", str(out)], capsys)
    assert code == 0 and str(out) in stdout
    text = out.read_text()
    assert "<svg" in text and "M1" in text


def _series(ax):
    """The labelled lines of an axes (matplotlib's own objects): label -> y data."""
    return {ln.get_label(): ln.get_ydata() for ln in ax.get_lines() if not ln.get_label().startswith("_")}


def test_plot_passes_png_several_snows(tmp_path, capsys, monkeypatch):
    """The figure the command writes, read from matplotlib's objects: four panels with their quantities and
    units, one series per snow in each, a legend naming the snows, and the plotted numbers those of
    solve_passes for each snow."""
    import snowwheel.viz as viz
    drawn = []
    real = viz.save_figure

    def keep(fig, path, fmt=None):
        drawn.append(fig)
        return real(fig, path, fmt)
    monkeypatch.setattr(viz, "save_figure", keep)
    out = tmp_path / "passes.png"
    code, _, _ = run(["plot", "passes", "--snow", "M1", "M5", "--depth", "0.15", "--passes", "2", "-o", str(out)],
                     capsys)
    assert code == 0 and out.read_bytes()[:4] == b"\x89PNG"
    [fig] = drawn
    axes = fig.axes
    assert len(axes) == 4
    assert [u in ax.get_ylabel() for ax, u in zip(axes, ("(m)", "(m)", "(-)", "(-)"))] == [True] * 4
    assert [ax.get_ylabel().split(" ")[0] for ax in axes] == ["sinkage", "final", "motion", "slip"]
    assert [ax.get_xlabel() for ax in axes[2:]] == ["pass number", "pass number"]
    legend = [t.get_text() for t in axes[0].get_legend().get_texts()]
    assert legend[:2] == ["M1", "M5"]
    for name in ("M1", "M5"):
        res = sw.solve_passes(snow=name, depth=0.15, passes=2)
        for ax, field in zip(axes, ("sinkage", "final_length", "motion_resistance_coefficient", "slip")):
            series = _series(ax)
            assert set(series) == {"M1", "M5"}, ax.get_ylabel()   # one series per snow
            assert list(series[name]) == pytest.approx([getattr(p, field) for p in res.passes], rel=1e-9)


@pytest.mark.parametrize("argv, needle", [
    (["plot", "passes", "--snow", "M9", "-o", "x.png"], "M9"),
    (["plot", "contact", "--depth", "-1", "-o", "x.svg"], "depth"),
    (["plot", "contact", "-o", "x.gif"], "format"),
    (["plot", "passes", "--bogus", "-o", "x.png"], "--bogus"),
])
def test_plot_bad_input_one_line_exit_2(argv, needle, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, err = run(argv, capsys)
    assert code == 2
    assert err.count("\n") == 1 and needle in err


@pytest.mark.parametrize("kind", ["contact", "traction"])
def test_plot_into_a_missing_folder_is_one_line_exit_2(kind, tmp_path, capsys):
    """Every figure is written through _files.write_atomic after check_writable: a missing folder is bad input,
    named before any solving (plot traction created the folder before, and exited 0)."""
    out = tmp_path / "no-such-folder" / f"{kind}.png"
    code, _, err = run(["plot", kind, "--snow", "M1", "--depth", "0.15", "-o", str(out)], capsys)
    assert code == 2 and err.count("\n") == 1 and "does not exist" in err and str(out) in err
    assert not out.parent.exists()


def test_report_self_contained(tmp_path, capsys):
    out = tmp_path / "report.html"
    code, _, _ = run(["report", "--snow", "M1", "--depth", "0.15", "--passes", "2", "-o", str(out)], capsys)
    assert code == 0
    html = out.read_text()
    # no network: nothing is loaded from elsewhere
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", html)
    assert "<script" not in html and "<link" not in html
    imgs = re.findall(r'src="data:image/svg\+xml;base64,([A-Za-z0-9+/=]+)"', html)
    assert len(imgs) == 2  # passes figure + contact of pass 1
    assert all(b"<svg" in base64.b64decode(i) for i in imgs)
    # inputs and the per-pass table, one row per pass with the model's values
    res = sw.solve_passes(snow="M1", depth=0.15, passes=2)
    table = html.split('<table class="passes">')[1].split("</table>")[0]
    assert table.count("<tr") == 1 + 2
    assert "<td>–</td>" not in table  # every column found on PassResult
    for p in res.passes:
        assert f"{p.sinkage:.4f}" in table and f"{p.motion_resistance_coefficient:.4f}" in table
    assert "230 kg/m³" in html and "1300.0 N" in html
    # validation: the published Table 13 sectors of M1 beside the model's, and only M1's
    assert "Validation against the dissertation" in html
    val = html.split("Validation against the dissertation")[1].split("<h2")[0]
    assert "flow sector (Table 13)" in val and "M1 0.15 m" in val and "M5" not in val
    assert f"{res.passes[0].flow_sector:.4g}" in val and "0.078" in val


def test_report_scenario_files(tmp_path, capsys):
    a = tmp_path / "a.toml"
    a.write_text('name = "m1-road"\nsnow = "M1"\ndepth = 0.15\npasses = 1\n')
    b = tmp_path / "b.toml"
    b.write_text('name = "m5-heavy"\nsnow = "M5"\ndepth = 0.15\npasses = 1\nload = 1200.0\n')
    case = load_scenario(b)
    assert (case.snow, case.depth, case.passes, case.load, case.name) == ("M5", 0.15, 1, 1200.0, "m5-heavy")
    out = tmp_path / "r.html"
    code, _, _ = run(["report", "--scenario", str(a), "--scenario", str(b), "-o", str(out)], capsys)
    assert code == 0
    html = out.read_text()
    assert "m1-road" in html and "m5-heavy" in html and "1200.0 N" in html
    val = html.split("Validation against the dissertation")[1].split("<h2")[0]
    assert "M1 0.15 m" in val and "M5 0.15 m" not in val  # M5 at 1200 N is not a published case


def test_report_scenario_errors_name_the_field(tmp_path, capsys):
    sc = tmp_path / "bad.toml"
    sc.write_text('snow = "M1"\ndepth = 0.15\npasses = 51\n')
    with pytest.raises(sw.InputError, match="passes"):
        load_scenario(sc)
    code, _, err = run(["report", "--scenario", str(sc), "-o", str(tmp_path / "r.html")], capsys)
    assert code == 2 and "passes" in err and err.count("\n") == 1


def test_report_lists_cases_without_equilibrium():
    res = sw.solve_passes(snow="M1", depth=0.15, passes=1)
    html = build_report([res], failures=[("M3, depth 0.60 m", "too_deep: snow deeper than the wheel")])
    assert "Cases without a solution" in html and "too_deep" in html
