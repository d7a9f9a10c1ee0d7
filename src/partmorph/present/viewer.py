"""A self-contained viewer page for interpolated sequences.

The page (index.html) plays one `.glb` per method (`gltf.write_glb`) with an
alpha slider and a method toggle. three.js and the page's code come bundled
in one classic script, copied beside the page: `npm run build` makes
`src/partmorph/static/viewer.js` from `viewer/viewer.js` and the npm package
three, and the Python package ships it. The sequences are embedded in
`sequences.js`, so the folder works offline and opened straight from disk.
"""

from __future__ import annotations

import base64
import html
import json
import os
import shutil
from collections.abc import Sequence
from pathlib import Path

from ..errors import PartmorphError
from ..io.artifacts import atomic_directory

# Inside the package, so that a regular (non-editable) install carries it.
BUNDLE = Path(__file__).resolve().parents[1] / "static" / "viewer.js"

PAGE = """<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
  body {{ margin: 0; font: 14px sans-serif; display: flex; flex-direction: column;
         height: 100vh; }}
  header {{ padding: 8px 12px; display: flex; gap: 16px; align-items: center;
           flex-wrap: wrap; border-bottom: 1px solid #ddd; }}
  #view {{ flex: 1; width: 100%; min-height: 0; display: block; }}
  input[type=range] {{ width: 320px; }}
</style>
</head>
<body>
<header>
  <strong>{title}</strong>
  <label>method <select id="method"></select></label>
  <label>alpha <input id="alpha" type="range" min="0" max="1" step="0.001"
    value="0"> <span id="alpha-value">0.000</span></label>
  <button id="play" type="button">play / pause</button>
</header>
<canvas id="view"></canvas>
<script src="sequences.js"></script>
<script src="viewer.js"></script>
</body>
</html>
"""


def bundle_path() -> Path:
    """The built viewer script; a clear error when it has not been built."""
    path = Path(os.environ.get("PARTMORPH_VIEWER_JS", BUNDLE))
    if not path.is_file():
        raise PartmorphError(
            f"the viewer script {path} is missing: run `npm ci && npm run build` "
            "in the source checkout, before `pip install .` for a regular install "
            "(or set PARTMORPH_VIEWER_JS)"
        )
    return path


def write_viewer(
    out_dir: str | os.PathLike,
    sequences: Sequence[tuple[str, str, str | os.PathLike]],
    title: str,
    up: Sequence[float],
    view: Sequence[float],
) -> Path:
    """Write the viewer folder: index.html, viewer.js, sequences.js.

    Parameters
    ----------
    out_dir : a directory that does not exist yet (or is empty).
    sequences : (name, label, glb file) per method, the first shown first.
    title : page title.
    up, view : (3,) the database's up axis and the direction towards the
        viewer (as for `render.fit_camera`).
    """
    if not sequences:
        raise PartmorphError("the viewer needs at least one sequence")
    bundle = bundle_path()
    data = {
        "title": title,
        "up": [float(c) for c in up],
        "view": [float(c) for c in view],
        "methods": [
            {
                "name": name,
                "label": label,
                "glb": base64.b64encode(Path(glb).read_bytes()).decode("ascii"),
            }
            for name, label, glb in sequences
        ],
    }
    with atomic_directory(out_dir) as tmp:
        (tmp / "index.html").write_text(PAGE.format(title=html.escape(title)))
        (tmp / "sequences.js").write_text(f"window.PARTMORPH = {json.dumps(data)};\n")
        shutil.copyfile(bundle, tmp / "viewer.js")
    return Path(out_dir)
