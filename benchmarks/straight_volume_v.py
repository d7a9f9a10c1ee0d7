"""The V of a volume that goes straight from the source's to the target's.

Usage: python benchmarks/straight_volume_v.py [RESULTS_DB_DIR ...]
       (default: results/hand and results/faust)

V (Eq. 4) measures each in-between's volume against the mean of the two
ends' volumes. A sequence whose volume went exactly from the source's to
the target's (V_lerp = 0) would score mean_i |alpha_i - 1/2| times
|vol_target - vol_source| over the unit: on databases whose shapes differ in
volume (Hand, FAUST), most of every method's V. (It is no lower bound: a
volume that stays at the ends' mean scores 0.) For the newest evaluation of
each database directory given (`evaluate/latest`), prints its mean over the
pairs, in the units of each pair's `scores.json`, beside every method's
mean V.
"""

from __future__ import annotations

import json
import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def straight_volume_v(db_dir: Path) -> dict:
    pairs = sorted((db_dir / "evaluate" / "latest").glob("*/*/scores.json"))
    if not pairs:
        raise SystemExit(f"no evaluation under {db_dir}/evaluate/latest")
    straight, V = [], {}
    for path in pairs:
        scores = json.loads(path.read_text())
        for method, s in scores.items():
            V.setdefault(method, []).append(s["V"])
        s = next(iter(scores.values()))
        alphas = [f["alpha"] for f in s["frames"]]
        spread = statistics.fmean(abs(a - 0.5) for a in alphas)
        straight.append(
            spread * abs(s["target_volume"] - s["source_volume"]) / s["unit"]
        )
    return {
        "pairs": len(pairs),
        "straight_volume_V": statistics.fmean(straight),
        "V": {method: statistics.fmean(v) for method, v in V.items()},
    }


def main() -> None:
    dirs = [Path(d) for d in sys.argv[1:]] or [
        ROOT / "results/hand",
        ROOT / "results/faust",
    ]
    print(json.dumps({d.name: straight_volume_v(d) for d in dirs}, indent=2))


if __name__ == "__main__":
    main()
