#!/usr/bin/env python3
"""Objects on a plane from one depth image: poses printed, an overlay written.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/locate.py                 # a frame it makes itself
    PYTHONPATH=build/python /usr/bin/python3 examples/python/locate.py --depth d.png --camera camera.json

Without --depth it renders the demo's frame (a 20 x 12 x 8 cm box on a floor) and prints how far the
located box is from where the scene put it.
"""

import argparse

import numpy as np

import pose6d


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--depth", help="16-bit depth PNG (default: the demo's synthetic frame)")
    parser.add_argument("--camera", help="camera.json (default: the RealSense D435)")
    parser.add_argument("--preset", default="standard", choices=["fast", "standard", "accurate"])
    parser.add_argument("--overlay", default="locate_overlay.png", help="the picture to write")
    args = parser.parse_args()

    truth = None
    if args.depth:
        depth = pose6d.read_depth(args.depth)
        camera = pose6d.read_camera(args.camera) if args.camera else pose6d.CameraIntrinsics.realsense_d435()
    else:
        scene = pose6d.make_box_scene()
        depth, camera, truth = scene["depth"], scene["camera"], scene["T_cam_box"]

    result = pose6d.Estimator("locate", preset=args.preset).estimate(depth, camera)
    if not result.ok:
        print(f"{result.reason.name}: {result.message}")
        return
    for k, box in enumerate(result.detections, 1):
        t = box.T_cam_obj[:3, 3]
        phi, theta, psi = np.degrees(pose6d.euler_xyz_from_rotation(box.T_cam_obj[:3, :3]))
        print(f"object {k}: {box.point_count} points, {' x '.join(f'{e * 1e3:.1f}' for e in box.extents)} mm")
        print(f"  t = ({t[0]:+.4f}, {t[1]:+.4f}, {t[2]:+.4f}) m, Euler XYZ = ({phi:+.2f}, {theta:+.2f}, {psi:+.2f}) deg")
    if truth is not None:  # the scene's box frame is its bottom-face centre; the locator's, its centre
        centre = truth @ np.array([0.0, 0.0, 0.04, 1.0])
        print(f"  centre error vs the scene: {np.linalg.norm(result.detections[0].T_cam_obj[:3, 3] - centre[:3]) * 1e3:.1f} mm")
    overlay = pose6d.draw_boxes(pose6d.depth_to_grey(depth), camera, [d.T_cam_obj for d in result.detections],
                                [d.extents for d in result.detections])
    pose6d.write_color(args.overlay, overlay)
    print(f"timings (ms): {', '.join(f'{s} {ms:.2f}' for s, ms in result.timings.items())}, total {result.total_ms:.2f}")
    print(f"wrote {args.overlay}")


if __name__ == "__main__":
    main()
