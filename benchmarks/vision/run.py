"""Vision benchmark: the camera picture, labelling and region measures, and a run carrying an object.

Each row is timed against a peer measured in the same run, so the ratios hold on a busy machine:

* render: GetCameraImage() at 320x240 (the table, 3 objects, 1 obstacle, the arm) against one
  numpy pass over the same pixel grid (a float64 add of two 320x240 arrays, times 10);
* label and measure: Label + RegionArea/RegionCentroid/RegionOrientation of every region against
  scikit-image's label + regionprops (area, centroid, orientation) on the same image;
* a 1,000-tick run with a held object and an obstacle (collision checks every tick, the table
  solid) against the same run with nothing to hit (an empty table that is not solid: no checks).

    python benchmarks/vision/run.py
"""

from __future__ import annotations

import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import timing  # noqa: E402  (benchmarks/timing.py)

from jointlang_kernel.robot import vision  # noqa: E402
from jointlang_kernel.robot.camera import camera_for, gray  # noqa: E402
from jointlang_kernel.robot.models import load_arm  # noqa: E402
from jointlang_kernel.robot.robot import Robot  # noqa: E402
from jointlang_kernel.robot.workspace import OBSTACLE_COLOR, color_rgb  # noqa: E402

RENDER_TARGET_MS = 20.0


def best(func, repeat: int = 7) -> float:
    return timing.best(func, repeat)


def scene_robot() -> Robot:
    robot = Robot("scara_gripper")
    robot.place("box", 30.0, 10.0, (6.0, 4.0, 4.0), 30.0, color_rgb("red"), True)
    robot.place("cylinder", -20.0, 20.0, (3.0, 3.0, 5.0), 0.0, color_rgb("blue"), True)
    robot.place("box", 10.0, -30.0, (5.0, 5.0, 3.0), -20.0, color_rgb("yellow"), True)
    robot.place("box", 0.0, -42.0, (10.0, 5.0, 8.0), 0.0, OBSTACLE_COLOR, False)
    robot.set_pose([60.0, -30.0, 0.0, 0.0])
    return robot


def render_row() -> None:
    robot = scene_robot()
    camera = camera_for(robot.workspace.camera, robot.arm)
    frames = robot.arm.frames(robot.q)
    shot = lambda: gray(camera.render(robot.workspace, robot.arm, frames))  # noqa: E731
    shot()
    ours = best(shot, 15)
    a, b = np.random.default_rng(0).random((2, 240, 320))
    peer = best(lambda: [a + b for _ in range(10)], 15)
    verdict = "ok" if ours * 1000 <= RENDER_TARGET_MS else "SLOWER THAN TARGET"
    print(f"render 320x240 (4 things + arm): {ours * 1000:7.2f} ms  "
          f"= {ours / peer:6.1f} x ten 320x240 float64 adds   (target <= {RENDER_TARGET_MS:g} ms: {verdict})")


def label_row() -> None:
    from skimage.measure import label as sk_label
    from skimage.measure import regionprops

    rng = np.random.default_rng(1)
    img = (rng.random((240, 320)) < 0.45).astype(float)   # many regions of many shapes

    def ours():
        labels = vision.label(img)
        for k in range(1, vision.num_regions(labels) + 1):
            vision.region_area(labels, k)
            vision.region_centroid(labels, k)
            vision.region_orientation(labels, k)

    def theirs():
        for p in regionprops(sk_label(img > 0, connectivity=2)):
            p.area, p.centroid, p.orientation  # noqa: B018

    def ours_label():
        vision.label(img)

    def theirs_label():
        sk_label(img > 0, connectivity=2)

    regions = vision.num_regions(vision.label(img))
    t_label, s_label = best(ours_label), best(theirs_label)
    t_all, s_all = best(ours, 3), best(theirs, 3)
    print(f"label 320x240 ({regions} regions):           {t_label * 1000:7.2f} ms  "
          f"= {t_label / s_label:6.2f} x skimage.measure.label")
    print(f"label + area/centroid/orientation of each: {t_all * 1000:7.1f} ms  "
          f"= {t_all / s_all:6.2f} x skimage label + regionprops")
    # the built-ins answer per region (RegionArea(L, k)); a course image has a handful of regions
    few = np.zeros((240, 320))
    for k in range(5):
        few[20 + 40 * k: 40 + 40 * k, 30 + 50 * k: 70 + 50 * k] = 1

    def ours_few():
        labels = vision.label(few)
        for k in range(1, 6):
            vision.region_area(labels, k), vision.region_centroid(labels, k), vision.region_orientation(labels, k)

    def theirs_few():
        for p in regionprops(sk_label(few > 0, connectivity=2)):
            p.area, p.centroid, p.orientation  # noqa: B018
    print(f"the same on a course image (5 regions):    {best(ours_few) * 1000:7.2f} ms  "
          f"= {best(ours_few) / best(theirs_few):6.2f} x skimage label + regionprops")


def carry_row() -> None:
    def run(loaded: bool) -> float:
        arm = load_arm("scara_gripper")
        robot = Robot(arm if loaded else dataclasses.replace(arm, stands_on_table=False))
        if loaded:
            robot.place("box", 45.0, 0.0, (4.0, 4.0, 4.0), 0.0, color_rgb("red"), True)
            robot.place("box", -40.0, -10.0, (6.0, 6.0, 40.0), 0.0, OBSTACLE_COLOR, False)
            robot.set_joint(3, 21.0)
            robot.grip(True)
            robot.set_joint(3, 11.0)
        robot.push(1, [1.0], 100.0)      # 1,000 ticks turning the shoulder 100 degrees, clear of the obstacle
        robot.stop_at(100.0)
        start = time.perf_counter()
        robot.start()
        robot.finish()
        elapsed = time.perf_counter() - start
        assert len(robot.recording) == 1001, len(robot.recording)
        assert robot.workspace.held == (1 if loaded else 0)
        return elapsed

    run(True)
    loaded = min(run(True) for _ in range(5))
    empty = min(run(False) for _ in range(5))
    print(f"1,000-tick run holding an object:          {loaded * 1000:7.2f} ms  "
          f"= {loaded / empty:6.2f} x the same run with nothing to hit ({empty * 1000:.2f} ms)")


def main() -> int:
    render_row()
    label_row()
    carry_row()
    return 0


if __name__ == "__main__":
    sys.exit(main())
