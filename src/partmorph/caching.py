"""The form in which the maths takes a cache.

fTetWild (`metrics.tetwild_volume`) and pymeshlab's remeshing
(`synthetic.articulated_family`) differ from run to run, so their first
result for an input is kept and used ever after. The maths itself touches no
file: the caller passes a `Cache`, such as `io.artifacts.DiskCache`, and None
computes every time.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any, Protocol

import numpy as np


class Cache(Protocol):
    """Returns `compute()`'s arrays for `inputs` and `settings`: the first
    result kept for them if there is one; `kind` names the cache in errors."""

    def __call__(
        self,
        inputs: Sequence[np.ndarray],
        settings: Mapping[str, Any],
        compute: Callable[[], Mapping[str, Any]],
        kind: str,
    ) -> Mapping[str, np.ndarray]: ...
