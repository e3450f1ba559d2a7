"""The numbers MagicToon prints for its model creator (Tables 1 and 2), typed from the paper.

Source: the MagicToon paper (``magictoon_paper.txt``), Sec. 5 "Performance": "we tested MagicToon
on a 1.3GHz iPad Mini 2 to model four example cartoon drawings (Figure 10)". Table 1 "Mesh
statistics for examples", Table 2 "Timing statistics for examples (ms)". Nothing here is
measured by us.

The "Triangles" row of Table 1 is not a triangle count. A closed genus-0 mesh of ``V`` vertices
has ``2 V - 4`` triangles, so ``R`` closed regions with ``V`` vertices in total have
``2 V - 4 R``; the printed figure is exactly three times that for Cherry (3 x 7172 = 21516) and
Bear (3 x 9144 = 27432), and within 3 x 8 (Bunny) and 3 x 4 (Tree) of it for the other two (a
region that is not a sphere, e.g. two pieces, changes ``4 R``). The printed number is the length
of the index buffer (3 indices per triangle), about six per vertex; see :func:`triangles_check`.
"""
from __future__ import annotations

__all__ = ["DRAWINGS", "TABLE1", "TABLE2", "TABLE2_STEPS", "DEVICE", "SPEEDUP_TARGET",
           "triangles_check", "targets_ms"]

#: The four example drawings (Figure 10), in the tables' column order.
DRAWINGS = ("Cherry", "Bunny", "Tree", "Bear")

#: Table 1: drawing -> {"regions", "vertices", "triangles" (as printed)}.
TABLE1 = {
    "Cherry": {"regions": 7, "vertices": 3600, "triangles": 21516},
    "Bunny": {"regions": 8, "vertices": 3036, "triangles": 18096},
    "Tree": {"regions": 11, "vertices": 2700, "triangles": 16056},
    "Bear": {"regions": 11, "vertices": 4594, "triangles": 27432},
}

#: The columns of Table 2.
from creator_nb.model.drawing import TABLE2_STEPS  # noqa: E402  (declared once, with the result)

#: Table 2 (ms): drawing -> {step: ms}.
TABLE2 = {
    "Cherry": {"segmentation": 89, "triangulation": 51, "inflation": 501, "total": 641},
    "Bunny": {"segmentation": 95, "triangulation": 38, "inflation": 512, "total": 645},
    "Tree": {"segmentation": 71, "triangulation": 55, "inflation": 576, "total": 702},
    "Bear": {"segmentation": 54, "triangulation": 61, "inflation": 583, "total": 698},
}

DEVICE = "1.3 GHz iPad Mini 2"

#: The issue's speed target: each column of Table 2 this many times below the paper's.
SPEEDUP_TARGET = 5.0


def triangles_check():
    """Per drawing: printed "triangles", ``2 V - 4 R`` (closed genus-0 regions) and printed / 3.

    Returns
    -------
    dict of name -> dict(printed, closed_mesh_triangles, printed_over_3, printed_over_closed)
    """
    out = {}
    for k, row in TABLE1.items():
        closed = 2 * row["vertices"] - 4 * row["regions"]
        out[k] = {"printed": row["triangles"], "closed_mesh_triangles": closed,
                  "printed_over_3": row["triangles"] / 3,
                  "printed_over_closed": row["triangles"] / closed}
    return out


def targets_ms(statistic="min"):
    """The 5x targets (ms) per Table 2 column: the paper's ``min`` (strict) or ``mean`` over drawings / 5."""
    out = {}
    for step in TABLE2_STEPS:
        vals = [TABLE2[d][step] for d in DRAWINGS]
        v = min(vals) if statistic == "min" else sum(vals) / len(vals)
        out[step] = v / SPEEDUP_TARGET
    return out
