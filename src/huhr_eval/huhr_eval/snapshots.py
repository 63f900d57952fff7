"""MuJoCo offscreen snapshots (and an optional GIF) of a run, from its recorded poses (evaluation).

A run directory holds no MuJoCo state, so each picture is a fresh model of the scenario's
planes with the robot posed from ``run.npz``: ground-truth position and orientation of
base_link and the six hip angles q (``qpos = q - pi``, as huhr_sim_bridge.sim sets them), then
``mj_forward`` and a render. Nothing is simulated.

It runs headless: ``MUJOCO_GL=osmesa`` (software, needs libosmesa6) unless MUJOCO_GL is set
already; ``render`` falls back to ``egl`` when osmesa cannot start. MuJoCo picks its GL backend
when it is imported, so huhr_eval.report runs this module as a child process:

    python -m huhr_eval.snapshots --run RUN.npz --scenario S --params P --out DIR \
        --at floor:120 --at transition:1015 --at wall:3500 [--gif DIR/run.gif --gif-frames 70]

It prints one line per file written.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path

import numpy as np

WIDTH, HEIGHT = 640, 480  # the model's offscreen buffer (mjcf: <visual><global offwidth/offheight>)
GIF_SIZE = (320, 240)


LOOKS = """
  <asset>
    <texture name="huhr_grid" type="2d" builtin="checker" rgb1=".62 .68 .74" rgb2=".50 .56 .63" width="256" height="256"/>
    <material name="huhr_grid" texture="huhr_grid" texrepeat="1 1" texuniform="true" reflectance="0"/>
    <texture name="huhr_sky" type="skybox" builtin="gradient" rgb1=".35 .55 .75" rgb2=".02 .08 .15" width="256" height="256"/>
  </asset>
"""
"""Rendering only: a checker on the planes (0.5 m squares, a depth cue) and a water-blue sky."""


def _camera(mujoco, position: np.ndarray, steep: bool):
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.lookat[:] = position
    cam.distance = 2.2
    cam.azimuth = 35.0  # looking along +x (towards the walls) from the -y side: floor and wall in view
    cam.elevation = -8.0 if steep else -28.0
    return cam


def _model(mujoco, params, scenario):
    from huhr_sim_bridge.mjcf import build_mjcf

    xml = build_mjcf(params, scenario.terrain)
    model = mujoco.MjModel.from_xml_string(xml.replace("<worldbody>", LOOKS + "  <worldbody>", 1))
    grid = model.material("huhr_grid").id
    for k in range(len(scenario.pitches)):
        g = model.geom(f"plane_{k}").id
        model.geom_matid[g] = grid
        model.geom_rgba[g] = (1.0, 1.0, 1.0, 1.0)
    model.vis.headlight.ambient[:] = (0.35, 0.35, 0.35)  # the sun shines down: light the walls too
    model.vis.headlight.diffuse[:] = (0.5, 0.5, 0.5)
    return model


def render_frames(params, scenario, run: dict[str, np.ndarray], indices: list[int], size: tuple[int, int] = (WIDTH, HEIGHT)):
    """RGB images (H, W, 3) of the robot at the given step indices."""
    import mujoco

    from huhr_core.attitude import body_attitude
    from huhr_sim_bridge.sim import JOINT_NAMES

    model = _model(mujoco, params, scenario)
    data = mujoco.MjData(model)
    hips = np.array([model.jnt_qposadr[model.joint(n).id] for n in JOINT_NAMES])
    renderer = mujoco.Renderer(model, size[1], size[0])
    frames = []
    try:
        for k in indices:
            x, y, z, w = np.asarray(run["orientation"][k], dtype=float) / np.linalg.norm(run["orientation"][k])
            data.qpos[0:3] = run["position"][k]
            data.qpos[3:7] = [w, x, y, z]
            data.qpos[hips] = np.asarray(run["q"][k], dtype=float) - math.pi
            mujoco.mj_forward(model, data)
            steep = abs(body_attitude(run["orientation"][k], 0.0).pitch) > 0.8
            renderer.update_scene(data, camera=_camera(mujoco, np.asarray(run["position"][k], dtype=float), steep))
            renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False  # no shadow acne on the 40 m planes
            frames.append(renderer.render().copy())
    finally:
        renderer.close()
    return frames


def main(argv: list[str] | None = None) -> int:
    os.environ.setdefault("MUJOCO_GL", "osmesa")
    ap = argparse.ArgumentParser(prog="python -m huhr_eval.snapshots")
    ap.add_argument("--run", required=True, help="run.npz (or trace.npz)")
    ap.add_argument("--scenario", required=True)
    ap.add_argument("--params", required=True)
    ap.add_argument("--out", required=True, help="directory for snapshot_<name>.png")
    ap.add_argument("--at", action="append", default=[], help="NAME:STEP_INDEX, repeatable")
    ap.add_argument("--gif", default=None, help="also write this GIF of the whole run")
    ap.add_argument("--gif-frames", type=int, default=70)
    args = ap.parse_args(argv)

    from PIL import Image

    from huhr_core.params import load_params
    from huhr_core.scenario import load_scenario

    params, scenario = load_params(args.params), load_scenario(args.scenario)
    with np.load(args.run) as npz:
        run = {k: npz[k] for k in ("position", "orientation", "q", "t")}
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    shots = [(name, int(k)) for name, k in (a.split(":") for a in args.at)]
    for (name, _), image in zip(shots, render_frames(params, scenario, run, [k for _, k in shots])):
        path = out / f"snapshot_{name}.png"
        Image.fromarray(image).save(path)
        print(path)
    if args.gif:
        n = len(run["t"])
        indices = sorted({int(round(i)) for i in np.linspace(0, n - 1, max(args.gif_frames, 2))})
        frames = [Image.fromarray(f) for f in render_frames(params, scenario, run, indices, GIF_SIZE)]
        span = float(run["t"][-1] - run["t"][0]) if n > 1 else 1.0
        duration_ms = max(int(round(1000 * span / len(frames) / 4)), 20)  # 4x real time
        frames[0].save(args.gif, save_all=True, append_images=frames[1:], duration=duration_ms, loop=0, optimize=True)
        print(args.gif)
    return 0


if __name__ == "__main__":
    sys.exit(main())
