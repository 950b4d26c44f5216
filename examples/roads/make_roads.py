"""Write a small SYNTHETIC set of strip roads over the example map grid (docs/maps.md, "Strip roads").

    python examples/maps/make_era5land_like.py -o grid.nc --lat 8 --lon 5 --days 4
    snowwheel map grid.nc --machine forwarder-8w -o map.zarr
    python examples/roads/make_roads.py -o roads.gpkg
    snowwheel roads roads.gpkg --map map.zarr --segment 500 -o roads-verdict.gpkg

Three lines in EPSG:4326 over the example grid (62.0-62.7 N, 25.0-25.4 E): one along the cell row at 62.3 N, one
from the south-west to the north-east corner across the deep ridge, one bent line (a MultiLineString of two
parts) in the north. Made up; the file's `note` column says so.
"""
from __future__ import annotations

import argparse


def make():
    import geopandas as gpd
    from shapely.geometry import LineString, MultiLineString
    lines = [LineString([(25.0, 62.3), (25.4, 62.3)]),
             LineString([(25.02, 62.02), (25.2, 62.35), (25.38, 62.68)]),
             MultiLineString([[(25.05, 62.6), (25.2, 62.55)], [(25.2, 62.55), (25.35, 62.65)]])]
    return gpd.GeoDataFrame({"name": ["row 62.3 N", "diagonal", "north bend"],
                             "note": ["SYNTHETIC strip road (examples/roads/make_roads.py)"] * 3},
                            geometry=lines, crs="EPSG:4326")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", required=True, help="GeoPackage (.gpkg) or GeoJSON (.geojson)")
    a = ap.parse_args(argv)
    g = make()
    g.to_file(a.output, driver="GPKG" if a.output.endswith(".gpkg") else "GeoJSON")
    print(f"wrote {a.output} (synthetic)")


if __name__ == "__main__":
    main()
