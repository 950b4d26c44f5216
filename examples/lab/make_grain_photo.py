"""A synthetic grain photograph with known axes (docs/measurements.md, "Grains from photographs").

    python examples/lab/make_grain_photo.py -o /tmp/grains        # grains.png and truth.csv
    snowwheel lab grains /tmp/grains/grains.png --scale-bar 5mm -o /tmp/grains/grains.json --figure /tmp/grains/fig.png

Bright ellipses on a dark plain background, five touching pairs, two cut by the image edge, a 5 mm scale bar,
40 px/mm (snowwheel.measurements.synthetic.grain_photo).
"""
import argparse
from pathlib import Path

import numpy as np

from snowwheel.measurements.synthetic import grain_photo


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", type=Path, required=True, help="folder to write grains.png and truth.csv")
    ap.add_argument("--seed", type=int, default=5)
    a = ap.parse_args()
    from skimage import io
    a.output.mkdir(parents=True, exist_ok=True)
    img, truth = grain_photo(a.seed)
    io.imsave(str(a.output / "grains.png"), (img * 255).round().astype(np.uint8), check_contrast=False)
    lines = ["row_px,col_px,a_mm,b_mm,angle_rad,kind"]
    lines += [f"{t['row']:.2f},{t['col']:.2f},{t['a_mm']:.5f},{t['b_mm']:.5f},{t['angle']:.5f},{t['kind']}"
              for t in truth]
    (a.output / "truth.csv").write_text("\n".join(lines) + "\n", encoding="utf-8")
    print(f"wrote {a.output / 'grains.png'}, {a.output / 'truth.csv'}")


if __name__ == "__main__":
    main()
