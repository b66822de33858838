"""Conversions to and from Open3D point clouds (Debian's python3-open3d), when open3d is installed."""

import numpy as np


def _open3d():
    try:
        import open3d
    except ImportError as error:  # raised at the call, so that `import pose6d` never needs open3d
        raise ImportError("pose6d.from_open3d / to_open3d need open3d (Debian: python3-open3d)") from error
    return open3d


def from_open3d(pcd):
    """The points of an open3d.geometry.PointCloud as float32 (N, 3), metres (no copy beyond the cast)."""
    _open3d()
    return np.asarray(pcd.points, dtype=np.float32)


def to_open3d(points, colors=None):
    """An open3d.geometry.PointCloud of points (N, 3); optional colours uint8 (N, 3) or float in [0, 1].

    Rows with a NaN coordinate (pixels without a measurement of an organised cloud) are left out, as
    Open3D's own depth conversion does. An organised (H, W, 3) array is flattened first.
    """
    o3d = _open3d()
    points = np.asarray(points).reshape(-1, 3)
    keep = np.isfinite(points).all(axis=1)
    pcd = o3d.geometry.PointCloud()
    pcd.points = o3d.utility.Vector3dVector(points[keep].astype(np.float64))
    if colors is not None:
        colors = np.asarray(colors).reshape(-1, 3)[keep]
        if colors.dtype == np.uint8:
            colors = colors / 255.0
        pcd.colors = o3d.utility.Vector3dVector(colors.astype(np.float64))
    return pcd
