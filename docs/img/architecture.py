"""Draws docs/img/architecture.png (run: .venv/bin/python docs/img/architecture.py)."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import FancyArrowPatch, FancyBboxPatch  # noqa: E402

BOXES = {
    # name: (x, y, w, h, colour, text)
    "files": (0.2, 6.6, 3.2, 1.1, "#e8eef7", "mission.yaml · robot.yaml\nfield.yaml · instructions"),
    "loader": (0.2, 4.9, 3.2, 1.1, "#d6e4f5", "loaders (mission, config)\nchecked against declared\nports and settings"),
    "registry": (4.3, 6.6, 3.4, 1.1, "#f4e3c7", "Registry\n(istallion.plugins entry points)"),
    "plugins": (8.6, 6.6, 3.2, 1.1, "#f9efdc", "plugins/*: behaviours,\nmodules (one per role)"),
    "tree": (0.2, 2.6, 3.2, 1.6, "#dcefdc", "py_trees tree\nbehaviours read inputs,\nwrite outputs\n(blackboard)"),
    "runner": (4.3, 2.6, 3.4, 1.6, "#e3dcf2", "Runner: one cycle\n1 driver.read()\n2 services update()\n3 tick (every tick_every)\n4 motor commands · 5 clock"),
    "robot": (8.6, 2.6, 3.2, 1.6, "#dcefdc", "Robot\nmodules by role (roles.py)\nclock · commands ·\nstop / e-stop requests"),
    "driver": (8.6, 0.3, 3.2, 1.4, "#f5d6d6", "Driver\nsim (pymunk) · ev3 (ev3dev2)\nread · command · stop_all"),
    "recorder": (4.3, 0.3, 3.4, 1.4, "#eeeeee", "Recorder\ntrace.jsonl · history\n→ summary.json, picture"),
    "clock": (0.2, 0.3, 3.2, 1.4, "#fff7c2", "executive clock\nSimClock / WallClock\n(every timer reads it)"),
}
ARROWS = [("files", "loader", ""), ("registry", "loader", "node types,\nimplementations"),
          ("plugins", "registry", "register()"), ("loader", "tree", "build()"),
          ("runner", "tree", "tick"), ("runner", "robot", "services,\ncommands"), ("robot", "driver", ""),
          ("runner", "recorder", "what happened"), ("runner", "clock", "advance")]


def centre(name):
    x, y, w, h = BOXES[name][:4]
    return x + w / 2, y + h / 2


def edge(name, towards):
    """Where the line from the box's centre towards a point leaves the box."""
    x, y, w, h = BOXES[name][:4]
    cx, cy = centre(name)
    dx, dy = towards[0] - cx, towards[1] - cy
    scale = min((w / 2 + 0.08) / abs(dx) if dx else 1e9, (h / 2 + 0.08) / abs(dy) if dy else 1e9)
    return cx + dx * scale, cy + dy * scale


def main(out):
    fig, ax = plt.subplots(figsize=(12, 8))
    for name, (x, y, w, h, colour, text) in BOXES.items():
        ax.add_patch(FancyBboxPatch((x, y), w, h, boxstyle="round,pad=0.05", fc=colour, ec="#555"))
        ax.text(x + w / 2, y + h / 2, text, ha="center", va="center", fontsize=10)
    for a, b, label in ARROWS:
        (x0, y0), (x1, y1) = edge(a, centre(b)), edge(b, centre(a))
        ax.add_patch(FancyArrowPatch((x0, y0), (x1, y1), arrowstyle="-|>", mutation_scale=14,
                                     shrinkA=0, shrinkB=0, color="#333"))
        if label:
            ax.text((x0 + x1) / 2 + 0.1, (y0 + y1) / 2, label, fontsize=8, color="#333")
    ax.set_xlim(0, 12)
    ax.set_ylim(0, 8)
    ax.axis("off")
    ax.set_title("iStallion: files → registry and loaders → tree, robot, driver; the loop records everything")
    fig.tight_layout()
    fig.savefig(out, dpi=90)


if __name__ == "__main__":
    main(os.path.join(os.path.dirname(os.path.abspath(__file__)), "architecture.png"))
