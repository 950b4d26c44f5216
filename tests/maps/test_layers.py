"""Layered snow grids: per-layer thickness and density read into per-cell snowpacks, the bulk for the emulator
(docs/maps.md, "Input", "Rules")."""
import functools
import json
import warnings
from dataclasses import replace

import numpy as np
import pytest
import xarray as xr

from snowwheel.errors import InputError
from snowwheel.maps import run_map, snow_inputs
from snowwheel.maps.cells import NUMBERS, CellInput, cell_layers, classify_input, machine_cell
from snowwheel.maps.synthetic import WEIGHT, cell as synthetic_cell
from snowwheel.maps.variables import read_mapping, snow_layers

DZ = np.array([0.05, 0.10, 0.15, np.nan])            # top down; the fourth layer empty
RHO = np.array([150.0, 250.0, 350.0, np.nan])
TSN = np.array([265.0, 270.0, 273.15, np.nan])        # the bottom layer at the melting point: moist


def crocus_grid(path, bottom_up=False, names=("SNOWDZ", "SNOWRHO", "SNOWTEMP")):
    """2 days x 4 layers x 3 x 2 cells of Crocus-like layers (top down, or bottom up): the layers above in every
    cell, thickness scaled by 0.8 to 1.3 across the cells, density +20 kg/m3 on day 2; cell (0, 1) without
    snow (every thickness 0), cell (1, 0) missing (NaN), cell (2, 1) with a 30 kg/m3 top layer (bad)."""
    scale = np.array([[0.8, 0.9], [1.0, 1.1], [1.2, 1.3]])
    dz = DZ[None, :, None, None] * scale[None, None] * np.ones((2, 1, 1, 1))
    rho = RHO[None, :, None, None] + np.array([0.0, 20.0])[:, None, None, None] + np.zeros((1, 1, 3, 2))
    tsn = TSN[None, :, None, None] + np.zeros((2, 1, 3, 2))
    dz[:, :3, 0, 1] = 0.0
    dz[:, :, 1, 0] = np.nan
    rho[:, 0, 2, 1] = 30.0
    if bottom_up:
        dz, rho, tsn = (a[:, ::-1] for a in (dz, rho, tsn))
    dims = ("time", "snow_layer", "y", "x")
    ds = xr.Dataset({names[0]: (dims, dz, {"units": "m"}), names[1]: (dims, rho, {"units": "kg m-3"}),
                     names[2]: (dims, tsn, {"units": "K"})},
                    coords={"time": np.array(["2024-01-01", "2024-01-02"], dtype="datetime64[ns]"),
                            "y": [0.0, 1000.0, 2000.0], "x": [0.0, 1000.0]})
    ds.to_netcdf(path)
    return path


def test_the_bulk_of_the_layers(tmp_path):
    """Cell (0, 0), day 1: thicknesses 0.04, 0.08, 0.12 m: depth 0.24 m; density (0.04 x 150 + 0.08 x 250 + 0.12 x
    350) / 0.24 = 283.33 kg/m3; liquid water 0.12 x 1.5 % / 0.24 = 0.75 % (only the bottom layer is at 0 C)."""
    ds = xr.open_dataset(crocus_grid(tmp_path / "c.nc"))
    depth, rho, lw, desc = snow_inputs(ds)
    assert float(depth[0, 0, 0]) == pytest.approx(0.24, rel=1e-12)
    assert float(rho[0, 0, 0]) == pytest.approx((0.04 * 150 + 0.08 * 250 + 0.12 * 350) / 0.24, rel=1e-12)
    assert float(lw[0, 0, 0]) == pytest.approx(0.0075, rel=1e-12)
    assert float(rho[1, 0, 0]) == pytest.approx(283.333333333 + 20.0, rel=1e-9)
    assert float(depth[0, 0, 1]) == 0.0 and np.isnan(float(depth[0, 1, 0]))
    assert desc["layer_thickness"] == "SNOWDZ (Crocus name, m)"
    assert desc["layers"].startswith("4 layers on dimension 'snow_layer', top-down (Crocus")
    assert desc["density_rule"].startswith("bulk of the layers: depth-weighted")
    lay = snow_layers(ds)
    assert lay.thickness.dims == ("time", "y", "x", "layer")
    classes = classify_input(depth.values, rho.values, lw.values, 0.0,
                             np.stack([lay.thickness.values, lay.density.values, lay.liquid_water.values], -1))
    assert classes[0, 0, 1].startswith("no-snow") and classes[0, 1, 0] == "bad: snow depth (or water equivalent) " \
        "missing" and classes[0, 2, 1] == "bad: a snow layer's density missing or outside 50-700 kg/m3"
    assert (classes[:, 0, 0] == "").all() and (classes == "").sum() == 2 * 3


def test_another_order_and_names_from_a_mapping_file(tmp_path):
    """Bottom-up layers named dz / rho / ts: the mapping file's [layers] order puts them top down (the same
    layers and bulk as the Crocus grid); without an order, or with a layer variable but no thickness, one line."""
    top = snow_layers(xr.open_dataset(crocus_grid(tmp_path / "c.nc")))
    ds = xr.open_dataset(crocus_grid(tmp_path / "b.nc", bottom_up=True, names=("dz", "rho", "ts")))
    m = tmp_path / "m.toml"
    m.write_text('[variables]\nlayer_thickness = "dz"\nlayer_density = "rho"\nlayer_temperature = "ts"\n'
                 '[layers]\norder = "bottom-up"\n', encoding="utf-8")
    lay = snow_layers(ds, read_mapping(m))
    np.testing.assert_array_equal(lay.thickness.values, top.thickness.values)
    np.testing.assert_array_equal(lay.liquid_water.values, top.liquid_water.values)
    assert "bottom-up (mapping file)" in lay.desc["layers"]
    m.write_text('[variables]\nlayer_thickness = "dz"\nlayer_density = "rho"\n', encoding="utf-8")
    with pytest.raises(InputError) as e:
        snow_layers(ds, read_mapping(m))
    assert str(e.value).startswith("layer_order = None is invalid; allowed: top-down or bottom-up")
    m.write_text('[variables]\nlayer_density = "rho"\n', encoding="utf-8")
    with pytest.raises(InputError, match="layer_thickness = None is invalid"):
        snow_layers(ds, read_mapping(m))
    m.write_text('[variables]\nlayer_thickness = "dz"\n[layers]\norder = "sideways"\n', encoding="utf-8")
    with pytest.raises(InputError, match="mapping.layers.order = 'sideways' is invalid"):
        read_mapping(m)


def top_layer_cell(machine, c: CellInput) -> dict:
    """A stand-in for a layered model: maps.synthetic.cell at the cell's depth and bulk liquid water and its top
    layer's density (the bulk density where the cell has no layers)."""
    return synthetic_cell(machine, replace(c, density=c.layers[0][1]) if c.layers else c)


def test_exact_runs_the_layers_and_the_check_measures_the_emulator_against_them(tmp_path):
    """--exact hands each cell its layers (the stand-in answers at the top layer's density, 150 or 170 kg/m3); the
    emulator reads the bulk (283.3 or 303.3 kg/m3), and its error check compares it with the layered model: the
    synthetic spare pull changes by 2e5 x 0.0005 + 10 = 110 N per kg/m3, so every compared cell is off by
    110 x 133.3 N = 14,667 N, 6.23 % of the weight."""
    grid = crocus_grid(tmp_path / "c.nc")
    ex = xr.open_zarr(run_map(grid, tmp_path / "ex.zarr", machine="forwarder-8w", model=top_layer_cell,
                              exact=True, workers=0).output)
    depth, rho, lw, _ = snow_inputs(xr.open_dataset(grid))
    for t, y, x in ((0, 0, 0), (1, 2, 0), (0, 1, 1)):
        c = CellInput(depth=float(depth[t, y, x]), density=float(RHO[0] + 20 * t), liquid_water=float(lw[t, y, x]))
        assert float(ex.spare_drawbar_pull_N[t, y, x]) == pytest.approx(synthetic_cell(None, c)
                                                                        ["spare_drawbar_pull_N"], rel=1e-12)
    assert list(ex.verdict.values[0, :, 1]) == ["no-snow", "go", "bad"]
    assert json.loads(ex.attrs["input_variables"])["layers_method"].startswith("--exact: the full model on each")
    em = run_map(grid, tmp_path / "em.zarr", machine="forwarder-8w", model=top_layer_cell, check_sample=100,
                 layers_method="bulk")
    assert em.layers_method == "bulk" and em.layer_cells == {"emulated": 6, "exact": 0}
    chk = em.error_check
    # the check draws its cells with replacement from the 12 cell-days: some of the 6 valid ones, each once
    assert 3 <= chk["sampled"] <= 6 and chk["spare_compared"] == chk["sampled"] and chk["verdict_agreement"] == 1.0
    assert chk["median_spare_error_of_load"] == pytest.approx(110.0 * (283.3333333 - 150.0) / WEIGHT, rel=1e-6)
    store = xr.open_zarr(tmp_path / "em.zarr")
    assert "error check measures it against the full model on the cells' layered snowpacks" in \
        json.loads(store.attrs["input_variables"])["layers_method"]
    assert chk["exact_in_sample"] == 0 and (store.reason_node.values[store.verdict.values == "go"] >= 0).all()
    assert json.loads(store.attrs["layers_routing"]) == {
        "method": "bulk", "density_tolerance_of_bulk": None, "liquid_water_tolerance": None,
        "emulated_cell_days": 6, "exact_cell_days": 0}


def mixed_grid(path):
    """2 days x 3 layers x 2 x 2 cells of 0.1 m layers (cell (0, 1): 0.1 m over 0.2 m, no third layer), density
    +20 kg/m3 on day 2: (0, 0) 250 / 260 / 270 kg/m3, dry (every layer within 3.9 % of its bulk 260: emulated);
    (0, 1) 150 over 350 kg/m3, dry (bulk 283.3: the top 47 % below it, solved); (1, 0) 300 kg/m3 throughout, the
    bottom layer moist (1.5 % against the bulk's 0.5 %: solved); (1, 1) 290 / 300 / 310 kg/m3, all moist (within
    3.4 % and 0 % by volume: emulated)."""
    dz = np.array([[[0.1, 0.1], [0.1, 0.1]], [[0.1, 0.2], [0.1, 0.1]], [[0.1, np.nan], [0.1, 0.1]]])
    rho = np.array([[[250.0, 150.0], [300.0, 290.0]], [[260.0, 350.0], [300.0, 300.0]],
                    [[270.0, np.nan], [300.0, 310.0]]])
    tsn = np.array([[[265.0, 265.0], [265.0, 273.15]], [[265.0, 265.0], [265.0, 273.15]],
                    [[265.0, np.nan], [273.15, 273.15]]])
    dims = ("time", "snow_layer", "y", "x")
    ds = xr.Dataset({"SNOWDZ": (dims, np.stack([dz, dz]), {"units": "m"}),
                     "SNOWRHO": (dims, np.stack([rho, rho + 20.0]), {"units": "kg m-3"}),
                     "SNOWTEMP": (dims, np.stack([tsn, tsn]), {"units": "K"})},
                    coords={"time": np.array(["2024-01-01", "2024-01-02"], dtype="datetime64[ns]"),
                            "y": [0.0, 1000.0], "x": [0.0, 1000.0]})
    ds.to_netcdf(path)
    return path


def test_hybrid_emulates_the_cells_near_their_bulk_and_solves_the_others(tmp_path):
    """The default with the emulator: (0, 0) and (1, 1) emulated on their bulk (the synthetic spare pull is linear
    in depth and density, so the table gives the bulk cell's value: at (0, 0) day 1, depth 0.3 m, 260 kg/m3, dry:
    2e5 x (0.6 + 0.0005 x 10 - 0.3) + 2,600 = 63,600 N), (0, 1) and (1, 0) solved by the layered stand-in exactly
    (its answer, bit for bit); the error check counts the solved cells of its sample as agreeing and compares the
    emulated ones, each 10 kg/m3 above its top layer: 110 x 10 N = 1,100 N, 0.467 % of the weight."""
    grid = mixed_grid(tmp_path / "mixed.nc")
    s = run_map(grid, tmp_path / "h.zarr", machine="forwarder-8w", model=top_layer_cell, check_sample=100)
    assert s.layers_method == "hybrid" and s.layer_cells == {"emulated": 4, "exact": 4}
    assert s.counts["go"] == 8
    ds = xr.open_zarr(s.output)
    depth, rho, lw, _ = snow_inputs(xr.open_dataset(grid))
    lay = snow_layers(xr.open_dataset(grid))
    layers = np.stack([lay.thickness.values, lay.density.values, lay.liquid_water.values], -1)
    for t in (0, 1):
        for y, x in ((0, 1), (1, 0)):
            c = CellInput(depth=float(depth[t, y, x]), density=float(rho[t, y, x]), liquid_water=float(lw[t, y, x]),
                          layers=cell_layers(layers[t, y, x]))
            want = top_layer_cell(None, c)
            assert ds.verdict.values[t, y, x] == want["verdict"] and ds.reason.values[t, y, x] == want["reason"]
            for k in NUMBERS:
                assert float(ds[k][t, y, x]) == want[k], (t, y, x, k)
            assert int(ds.reason_node[t, y, x]) == -1
        for y, x in ((0, 0), (1, 1)):
            bulk = synthetic_cell(None, CellInput(depth=float(depth[t, y, x]), density=float(rho[t, y, x]),
                                                  liquid_water=float(lw[t, y, x])))
            assert float(ds.spare_drawbar_pull_N[t, y, x]) == pytest.approx(bulk["spare_drawbar_pull_N"], rel=1e-9)
            assert int(ds.reason_node[t, y, x]) >= 0
    assert float(ds.spare_drawbar_pull_N[0, 0, 0]) == pytest.approx(63600.0, rel=1e-9)
    assert float(lw[0, 1, 0]) == pytest.approx(0.005, rel=1e-12)
    chk = s.error_check
    assert chk["exact_in_sample"] >= 1 and chk["spare_compared"] >= 1
    assert chk["exact_in_sample"] + chk["spare_compared"] == chk["sampled"] and chk["verdict_agreement"] == 1.0
    assert chk["median_spare_error_of_load"] == pytest.approx(1100.0 / WEIGHT, rel=1e-6)
    assert chk["max_spare_error_of_load"] == pytest.approx(1100.0 / WEIGHT, rel=1e-6)
    assert json.loads(ds.attrs["layers_routing"]) == {
        "method": "hybrid", "density_tolerance_of_bulk": 0.1, "liquid_water_tolerance": 0.005,
        "emulated_cell_days": 4, "exact_cell_days": 4}
    assert json.loads(ds.attrs["input_variables"])["layers_method"].startswith(
        "hybrid (the emulator's default): a cell whose every layer's density is within 10% of its bulk density and "
        "liquid water within 0.5 % by volume")
    assert ds.attrs["method"].endswith("the full model on the layered cells not near their bulk (layers_routing)")
    ex = run_map(grid, tmp_path / "x.zarr", machine="forwarder-8w", model=top_layer_cell, exact=True, workers=0)
    assert ex.layers_method == "exact" and ex.layer_cells == {"emulated": 0, "exact": 8}
    np.testing.assert_array_equal(xr.open_zarr(ex.output).rut_depth_m.values[:, [0, 1], [1, 0]],
                                  ds.rut_depth_m.values[:, [0, 1], [1, 0]])


def test_nonsense_layer_methods_are_one_line(tmp_path, example_nc):
    grid = mixed_grid(tmp_path / "mixed.nc")
    for kw, allowed in (({"exact": True, "layers_method": "bulk"}, "exact (or none) with --exact"),
                        ({"layers_method": "exact"}, "hybrid or bulk with the emulator (every cell exact: --exact)"),
                        ({"layers_method": "sideways"}, "hybrid, bulk or exact")):
        with pytest.raises(InputError) as e:
            run_map(grid, tmp_path / "n.zarr", machine="forwarder-8w", model=top_layer_cell, **kw)
        assert str(e.value) == f"layers_method = {kw['layers_method']!r} is invalid; allowed: {allowed}" + \
            (": the full model in every cell" if "exact" in kw else "")
    with pytest.raises(InputError, match=r"layers_method = 'hybrid' is invalid; allowed: none on a grid of bulk"):
        run_map(example_nc, tmp_path / "b.zarr", machine="forwarder-8w", model=top_layer_cell,
                layers_method="hybrid")
    assert not (tmp_path / "n.zarr").exists() and not (tmp_path / "b.zarr").exists()


def test_the_full_model_on_a_layered_cell():
    """A one-layer cell is the bulk cell exactly (docs/machines.md: a snowpack of one layer gives the one-snow
    answer); a cell of two layers, soft over dense, reaches drive as a snowpack and answers otherwise than its
    bulk."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        bulk = machine_cell("forwarder-8w", CellInput(depth=0.4, density=250.0, liquid_water=0.0))
        one = machine_cell("forwarder-8w", CellInput(depth=0.4, density=250.0, liquid_water=0.0,
                                                     layers=((0.4, 250.0, 0.0),)))
        two = machine_cell("forwarder-8w", CellInput(depth=0.4, density=250.0, liquid_water=0.0,
                                                     layers=((0.2, 150.0, 0.0), (0.2, 350.0, 0.0))))
    assert one == bulk
    assert (two["verdict"], two["spare_drawbar_pull_N"]) != (bulk["verdict"], bulk["spare_drawbar_pull_N"])


def test_a_hybrid_chunk_on_the_real_model_and_a_pool(tmp_path):
    """The real model reaches the chunk task: in a hybrid chunk (a table of the synthetic model), the cell of soft
    over dense snow gets machine_cell's answer on its layers, bit for bit, the one-density cell the table's; a
    local pool of two maps the mixed grid as this process does."""
    from snowwheel.maps.emulator import build_table, emulate, table_axes
    from snowwheel.maps.run import compute_block
    dn, rn, wn, sn, ex = table_axes(0.5, 200.0, 400.0, [0.0])
    table = build_table("forwarder-8w", functools.partial(synthetic_cell, None), WEIGHT, dn, rn, wn, sn,
                        exact_axes=ex)
    layers = np.array([[[0.2, 150.0, 0.0], [0.2, 350.0, 0.0]], [[0.2, 250.0, 0.0], [0.2, 260.0, 0.0]]])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        blk = compute_block(np.array([0.4, 0.4]), np.array([250.0, 255.0]), np.zeros(2), machine="forwarder-8w",
                            model=machine_cell, table_json=table.to_json(), layers=layers, hybrid=True)
        want = machine_cell("forwarder-8w", CellInput(depth=0.4, density=250.0, liquid_water=0.0,
                                                      layers=((0.2, 150.0, 0.0), (0.2, 350.0, 0.0))))
    assert list(blk["exact_cell"]) == [True, False] and list(blk["reason_node"][:1]) == [-1]
    assert blk["verdict"][0].decode() == want["verdict"] and blk["reason"][0].decode() == want["reason"]
    for k in NUMBERS:
        np.testing.assert_equal(blk[k][0], want[k])
    assert blk["spare_drawbar_pull_N"][1] == pytest.approx(
        float(emulate(table, [0.4], [255.0], [0.0])["spare_drawbar_pull_N"][0]), rel=1e-12)
    grid = mixed_grid(tmp_path / "mixed.nc")
    one = run_map(grid, tmp_path / "one.zarr", machine="forwarder-8w", model="snowwheel.maps.synthetic:cell",
                  check_sample=0)
    two = run_map(grid, tmp_path / "two.zarr", machine="forwarder-8w", model="snowwheel.maps.synthetic:cell",
                  check_sample=0, processes=2)
    assert one.layer_cells == two.layer_cells == {"emulated": 4, "exact": 4}
    a, b = xr.open_zarr(one.output), xr.open_zarr(two.output)
    for k in ("verdict", "reason", "reason_node", *NUMBERS):
        np.testing.assert_array_equal(a[k].values, b[k].values)
