"""Draws docs/architecture.png: the data flow from files to results (run from the repository root).

    python tools/draw_architecture.py
"""

from pathlib import Path

from matplotlib.figure import Figure
from matplotlib.patches import FancyArrowPatch, FancyBboxPatch

OUT = Path(__file__).resolve().parents[1] / "docs" / "architecture.png"

#: box name -> (x, y, width, height, title, lines, colour)
BOXES = {
    "files": (0.2, 5.6, 2.6, 1.5, "files", ["assemblies/*.yaml", "components/ (data)",
                                            "study files, saved models"], "#fff2cc"),
    "parts": (3.6, 5.6, 2.8, 1.5, "masst.parts", ["component_types (registry),",
                                                  "builders (read no files):", "modal, rotor, pilot"],
              "#d5e8d4"),
    "io": (7.2, 5.6, 2.6, 1.5, "masst.io", ["save_<kind> / load_<kind>",
                                            "modal tables, rotor matrices", "nastran, uff; atomic"],
           "#dae8fc"),
    "numerics": (10.6, 5.6, 2.6, 1.5, "numerics", ["masst.sweep, masst.indices",
                                                   "masst.stability, trim,", "timedomain"],
                 "#f5f5f5"),
    "loader": (0.2, 3.3, 2.6, 1.7, "masst.loader", ["assembly_file: read + check",
                                                     "analysis_spec: the analyses'",
                                                     "specs from the file"], "#dae8fc"),
    "asm": (3.6, 3.3, 2.8, 1.7, "masst.assembly", ["Assembly: components,",
                                                   "connections, parameters,",
                                                   "analyses  .build()"], "#d5e8d4"),
    "system": (7.2, 3.3, 2.6, 1.7, "masst.core", ["System (state space)", "Structure (M, C, K)",
                                                  "couple + interconnect"], "#d5e8d4"),
    "analyses": (10.6, 3.3, 2.6, 1.7, "masst.analyses", ["registry: ANALYSES", "sweep, gvi, modes,",
                                                         "modes_sweep, stability"], "#e1d5e7"),
    "cli": (3.6, 0.9, 2.8, 1.5, "masst.cli / commands", ["runs the registry; prints",
                                                         "each analysis' lines"], "#f8cecc"),
    "report": (7.2, 0.9, 2.6, 1.5, "masst.report", ["html: renders results", "CSV + report.h5"],
               "#f8cecc"),
    "batch": (10.6, 0.9, 2.6, 1.5, "masst.batch", ["study, runner (Dask)", "case_store, summary",
                                                   "best/worst reuse results"], "#f8cecc"),
}

#: (from, to, label, anchor on "from", anchor on "to"); anchors None: the sides facing each other
ARROWS = [("files", "loader", "read", None, None), ("loader", "asm", "produces", None, None),
          ("parts", "asm", "types", None, None),
          ("io", "asm", "files", (7.2, 5.9), (5.9, 5.0)),
          ("asm", "system", "build", None, None), ("system", "analyses", "model", None, None),
          ("numerics", "io", "save / load", None, None),
          ("numerics", "analyses", "kernels", None, None),
          ("analyses", "batch", "results", None, None),
          ("analyses", "report", "", (11.2, 3.3), (9.2, 2.4)),
          ("analyses", "cli", "", (10.9, 3.3), (6.4, 2.1))]

#: The import layers of tests/test_import_graph.py (LAYERS), from the top: a package
#: imports only its own layer or the ones below.
LAYERS = ["batch, cli, commands, time_cli", "loader", "analyses", "report",
          "assembly, library, trim, timedomain,\nindices, stability, identify, describe",
          "io", "parts, sweep", "core",
          "errors, _version, data_paths, yaml_cache,\nharmonic_numbers, mode_labels"]


def _anchor(box, toward):
    x, y, w, h = box[:4]
    cx, cy = x + w / 2, y + h / 2
    tx, ty = toward
    dx, dy = tx - cx, ty - cy
    if abs(dx) * h > abs(dy) * w:
        return (x + w if dx > 0 else x, cy)
    return (cx, y + h if dy > 0 else y)


def draw(path: Path = OUT) -> Path:
    fig = Figure(figsize=(16.9, 7.9), dpi=100)
    ax = fig.add_axes([0, 0, 1, 1])
    ax.set_xlim(0, 16.9)
    ax.set_ylim(0.4, 7.9)
    ax.axis("off")
    for x, y, w, h, title, lines, colour in BOXES.values():
        ax.add_patch(FancyBboxPatch((x, y), w, h, boxstyle="round,pad=0.05", fc=colour, ec="0.3"))
        ax.text(x + w / 2, y + h - 0.25, title, ha="center", va="top", fontsize=11,
                weight="bold", family="monospace")
        for k, line in enumerate(lines):
            ax.text(x + w / 2, y + h - 0.65 - 0.3 * k, line, ha="center", va="top", fontsize=8.5)
    for a, b, label, p, q in ARROWS:
        ba, bb = BOXES[a], BOXES[b]
        ca = (ba[0] + ba[2] / 2, ba[1] + ba[3] / 2)
        cb = (bb[0] + bb[2] / 2, bb[1] + bb[3] / 2)
        p = p or _anchor(ba, cb)
        q = q or _anchor(bb, ca)
        ax.add_patch(FancyArrowPatch(p, q, arrowstyle="-|>", mutation_scale=14, lw=1.3,
                                     color="0.25"))
        if label:
            ax.text((p[0] + q[0]) / 2 + 0.08, (p[1] + q[1]) / 2 + 0.08, label, fontsize=8,
                    color="0.2", style="italic")
    ax.text(6.7, 7.75, "MASST-py data flow: files -> Assembly -> model -> analyses -> outputs",
            ha="center", va="top", fontsize=12)
    # the import layers beside the flow
    x0, w, top, step = 13.75, 3.05, 7.1, 0.68
    ax.text(x0 + w / 2, 7.75, "import layers", ha="center", va="top", fontsize=12)
    for k, names in enumerate(LAYERS):
        y = top - (k + 1) * step
        ax.add_patch(FancyBboxPatch((x0, y + 0.06), w, step - 0.12, boxstyle="round,pad=0.02",
                                    fc="#f5f5f5", ec="0.5"))
        ax.text(x0 + w / 2, y + step / 2, names, ha="center", va="center", fontsize=7.8,
                family="monospace")
    ax.text(x0 + w / 2, top - len(LAYERS) * step - 0.12, "a package imports only its own layer\n"
            "or the layers below (no cycle)", ha="center", va="top", fontsize=8, style="italic")
    fig.savefig(path)
    return path


if __name__ == "__main__":
    print(draw())
