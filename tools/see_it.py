"""docs/see-it.png: the vehicle in 3D, drawn with matplotlib from a recording's URDF and /tf.

    bash tools/with_env.sh python tools/see_it.py                   # fly, record, draw
    bash tools/with_env.sh python tools/see_it.py --mcap run.mcap   # draw a recording

Without ``--mcap`` it flies ``hover_bringup --scenario position_step_x --controller
fuzzy_position --lockstep --record`` (about 20 s of sim time, lockstep: the same
picture every time) into a temporary folder. What it reads is what RViz2 or
Foxglove read: ``robot_description`` (the URDF: the arms' boxes and the rotor
discs with their materials, rotors placed by their fixed joints) and ``/tf``
(world -> base_link). Left: the flown trail with the vehicle every metre flown, drawn
``SNAPSHOT_SCALE`` times its size so it shows at the mission's scale; right: the
vehicle at true size at the sample of largest tilt (the step).
"""

from __future__ import annotations

import argparse
import math
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Optional, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "docs" / "see-it.png"
SNAPSHOT_EVERY_M = 1.0   # a snapshot of the vehicle per metre flown
SNAPSHOT_SCALE = 2.5
DISC_SIDES = 32


class Model:
    """The drawable parts of the URDF: arm segments and rotor discs in base_link (FLU) [m]."""

    def __init__(self, urdf: str) -> None:
        root = ET.fromstring(urdf)
        colours = {m.get("name"): tuple(float(v) for v in m.find("color").get("rgba").split())
                   for m in root.findall("material") if m.find("color") is not None}
        origins = {j.find("child").get("link"):
                   np.array([float(v) for v in j.find("origin").get("xyz").split()])
                   for j in root.findall("joint")}
        self.discs: list[tuple[np.ndarray, float, tuple]] = []   # (centre, radius, rgba)
        self.arms: list[tuple[np.ndarray, np.ndarray]] = []
        for link in root.findall("link"):
            for visual in link.findall("visual"):
                cyl = visual.find("geometry/cylinder")
                if cyl is not None:
                    self.discs.append((origins.get(link.get("name"), np.zeros(3)), float(cyl.get("radius")),
                                       colours[visual.find("material").get("name")]))
                box = visual.find("geometry/box")
                if box is not None and visual.get("name", "").startswith("arm"):
                    size = np.array([float(v) for v in box.get("size").split()])
                    axis = int(np.argmax(size))
                    half = np.zeros(3)
                    half[axis] = size[axis] / 2
                    self.arms.append((-half, half))
        if len(self.discs) != 4 or len(self.arms) != 2:
            raise ValueError(f"the URDF has {len(self.discs)} rotor discs and {len(self.arms)} arms, "
                             "not 4 and 2")


def rotation(q: Sequence[float]) -> np.ndarray:
    """The rotation matrix (body FLU -> world ENU) of a quaternion (x, y, z, w)."""
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def draw_vehicle(ax, model: Model, position: np.ndarray, q: Sequence[float], scale: float) -> None:
    r = rotation(q) * scale
    for a, b in model.arms:
        pts = np.array([position + r @ a, position + r @ b])
        ax.plot(*pts.T, color=(0.25, 0.25, 0.28), linewidth=2.5 if scale > 1 else 4)
    angles = np.linspace(0.0, 2 * math.pi, DISC_SIDES, endpoint=False)
    for centre, radius, rgba in model.discs:
        ring = np.stack([centre[0] + radius * np.cos(angles), centre[1] + radius * np.sin(angles),
                         np.full_like(angles, centre[2])], axis=1)
        world = position + ring @ r.T
        ax.add_collection3d(Poly3DCollection([world], facecolor=rgba, edgecolor=rgba[:3]))


def read_recording(path: Path) -> tuple[str, np.ndarray, np.ndarray, np.ndarray]:
    """(URDF, stamps [s], positions [m], quaternions xyzw) of world -> base_link."""
    from fuzzy_hover_control.mission.recorder import read_messages
    urdf: Optional[str] = None
    t, p, q = [], [], []
    for topic, msg in read_messages(path, ["/tf", "/robot_description"]):
        if topic == "/robot_description":
            urdf = msg.data
            continue
        for tr in msg.transforms:
            if tr.header.frame_id == "world" and tr.child_frame_id == "base_link":
                t.append(tr.header.stamp.sec + tr.header.stamp.nanosec * 1e-9)
                v, r = tr.transform.translation, tr.transform.rotation
                p.append((v.x, v.y, v.z))
                q.append((r.x, r.y, r.z, r.w))
    if urdf is None or not t:
        raise SystemExit(f"{path}: no robot_description or no /tf world -> base_link recorded")
    order = np.argsort(t)
    return urdf, np.array(t)[order], np.array(p)[order], np.array(q)[order]


def fly(out_dir: Path) -> Path:
    cmd = ["hover_bringup", "--scenario", "position_step_x", "--controller", "fuzzy_position",
           "--lockstep", "--record", "--quiet", "--out", str(out_dir)]
    print("flying:", " ".join(cmd), flush=True)
    subprocess.run(cmd, check=True)
    return out_dir / "run-fuzzy_position.mcap"


def tilt_rad(q: np.ndarray) -> np.ndarray:
    """The body z axis's angle from the vertical, per quaternion."""
    x, y = q[:, 0], q[:, 1]
    return np.arccos(np.clip(1 - 2 * (x * x + y * y), -1.0, 1.0))


def render(urdf: str, t: np.ndarray, p: np.ndarray, q: np.ndarray, out: Path) -> None:
    model = Model(urdf)
    fig = plt.figure(figsize=(11, 5.2))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    ax.plot(*p.T, color="tab:blue", linewidth=1.2, label="flown trail (/tf)")
    flown_m = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    for k in sorted(set(np.searchsorted(flown_m, np.arange(0.0, flown_m[-1], SNAPSHOT_EVERY_M)))):
        draw_vehicle(ax, model, p[k], q[k], SNAPSHOT_SCALE)
    draw_vehicle(ax, model, p[-1], q[-1], SNAPSHOT_SCALE)
    lo, hi = p.min(axis=0) - 0.8, p.max(axis=0) + 0.8
    mid_y = 0.5 * (lo[1] + hi[1])
    half = 0.5 * (hi[0] - lo[0])
    ax.set_xlim(lo[0], hi[0]); ax.set_ylim(mid_y - half, mid_y + half); ax.set_zlim(0, hi[2])  # noqa: E702
    ax.set_box_aspect((1.0, 1.0, 1.6))
    ax.set_xlabel("x east [m]"); ax.set_ylabel("y north [m]"); ax.set_zlabel("z up [m]")  # noqa: E702
    ax.set_title(f"position_step_x, fuzzy_position: climb to 8 m, 2 m step in x\n"
                 f"(the vehicle every {SNAPSHOT_EVERY_M:g} m flown, drawn {SNAPSHOT_SCALE:g}x)", fontsize=10)
    ax.view_init(elev=18, azim=-60)
    ax.legend(loc="upper left", fontsize=8)

    k = int(np.argmax(tilt_rad(q)))
    ax2 = fig.add_subplot(1, 2, 2, projection="3d")
    draw_vehicle(ax2, model, p[k], q[k], 1.0)
    r = rotation(q[k])
    for axis, colour in zip(range(3), ("red", "green", "blue")):   # base_link's x, y, z (FLU)
        tip = p[k] + 0.25 * r[:, axis]
        ax2.plot(*np.array([p[k], tip]).T, color=colour, linewidth=1.5)
    span = 0.3
    ax2.set_xlim(p[k][0] - span, p[k][0] + span); ax2.set_ylim(p[k][1] - span, p[k][1] + span)  # noqa: E702
    ax2.set_zlim(p[k][2] - span, p[k][2] + span)
    ax2.set_box_aspect((1, 1, 1))
    ax2.set_xlabel("x [m]"); ax2.set_ylabel("y [m]"); ax2.set_zlabel("z [m]")  # noqa: E702
    ax2.set_title(f"t = {t[k]:.2f} s, largest tilt {math.degrees(tilt_rad(q)[k]):.1f} deg (true size);\n"
                  "rotors green counter-clockwise, red clockwise; base_link axes x red, y green, z blue",
                  fontsize=9)
    ax2.view_init(elev=20, azim=-70)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    print(f"wrote {out}")


def main(argv: Optional[list[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mcap", type=Path, help="a recording of hover_bringup --record (default: fly one)")
    ap.add_argument("--out", type=Path, default=OUT, help="the PNG to write (default: docs/see-it.png)")
    args = ap.parse_args(argv)
    if args.mcap is not None:
        render(*read_recording(args.mcap), args.out)
        return 0
    with tempfile.TemporaryDirectory(prefix="see-it-") as tmp:
        render(*read_recording(fly(Path(tmp) / "run")), args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
