"""The paper's published figures (Tables 1 and 2), to print beside ours.

Source: Part-based data-driven shape interpolation, Computer-Aided Design
(2021), doi:10.1016/j.cad.2021.103027; also in ../shared/METHOD.md.
"""

from __future__ import annotations

TABLE1_STEP_METHODS = ("paper", "whole")
"""The methods whose step timings Table 1 gives (`TABLE1_STEPS`)."""
# Table 1 (ms, Intel i7 2.4 GHz): per (database, parts) the edge weights,
# path computations and Bezier computations of the paper's method ("paper";
# one part: M1).
TABLE1_STEPS = {
    ("scape", 1): (1049, 16.1, 3.7),
    ("scape", 2): (1862, 33.9, 3.9),
    ("scape", 5): (2108, 155.2, 19.1),
    ("scape", 9): (2126, 470.7, 36.7),
    ("hand", 1): (31, 3.7, 0.3),
    ("hand", 6): (62, 45.2, 1.8),
    ("hand", 11): (70, 133.5, 11.4),
    ("cat", 1): (15, 2.5, 1.9),
    ("cat", 5): (31, 8.8, 3.3),
    ("horse", 1): (23, 0.8, 0.6),
    ("horse", 7): (36, 9.1, 7.2),
    ("dancer", 1): (122, 3.1, 1.8),
    ("dancer", 7): (229, 44.9, 17.3),
    ("faust", 1): (1210, 24.65, 2.9),
    ("faust", 2): (1982, 50.88, 3.3),
    ("faust", 5): (2094, 210.31, 22.7),
    ("faust", 9): (2116, 755.3, 48.7),
    ("scape-A", 1): (8687, 144.3, 5.5),
    ("scape-A", 9): (16108, 4867, 119.5),
}
# Table 1, per-frame times (ms) of M1 (total), M2 and M5.
TABLE1_FRAME = {
    "scape": {"whole": 19.8, "linear": 1.1, "arap": 1300},
    "hand": {"whole": 4, "linear": 0.2, "arap": 149},
    "cat": {"whole": 4.4, "linear": 0.6, "arap": 757},
    "horse": {"whole": 1.4, "linear": 0.3, "arap": 890},
    "dancer": {"whole": 4.9, "linear": 0.4, "arap": 1068},
    "faust": {"whole": 27.55, "linear": 0.5, "arap": 713},
    "scape-A": {"whole": 149.8, "linear": 1, "arap": 1300},
}
# Table 2 (9-part SCAPE/FAUST, 11-part Hand): V and P (%) per method; the
# paper's own method is our "paper".
TABLE2 = {
    "scape": {
        "paper": (9, 0.4),
        "whole": (114, 0.9),
        "linear": (248, 0.9),
        "arap": (10, 0.5),
    },
    "hand": {
        "paper": (17, 1.2),
        "whole": (125, 1.3),
        "linear": (260, 2.5),
        "arap": (18, 1.4),
    },
    "cat": {
        "paper": (10, 0.5),
        "whole": (122, 0.9),
        "linear": (249, 2.1),
        "arap": (10, 0.4),
    },
    "horse": {
        "paper": (7, 0.2),
        "whole": (82, 0.6),
        "linear": (167, 0.8),
        "arap": (6, 0.2),
    },
    "dancer": {
        "paper": (12, 0.6),
        "whole": (68, 1.1),
        "linear": (193, 1.9),
        "arap": (14, 0.6),
    },
    "faust": {
        "paper": (8, 0.3),
        "whole": (92, 0.7),
        "linear": (205, 0.9),
        "arap": (8, 0.4),
    },
    "scape-A": {
        "paper": (4, 0.2),
        "whole": (76, 0.5),
        "linear": (248, 0.9),
        "arap": (10, 0.5),
    },
}
METHOD_NAMES = {
    "parts": "Ours",
    "paper": "Paper",
    "whole": "M1",
    "linear": "M2",
    "arap": "M5",
}
"""The methods' names in the tables: Ours is the gradient-domain `parts`,
Paper the paper's method as published."""


def method_code(name: str) -> str:
    """The method whose table name is `name` (`METHOD_NAMES` read backwards);
    a name that is no method's is returned as it is."""
    return {v: k for k, v in METHOD_NAMES.items()}.get(name, name)
