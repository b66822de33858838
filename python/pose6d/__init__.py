"""pose6d: 6-DoF object poses from RGB-D frames on a CPU.

The compiled extension ``pose6d._pose6d`` holds the bindings of the C++ library; this package
re-exports them and adds what is Python's own: the BOP estimate loop of ``pose6d estimate`` and
Open3D conversions. Submodules (e.g. a future ``pose6d.dask``) live beside this file.

    import pose6d
    scene = pose6d.make_box_scene()
    est = pose6d.Estimator("locate", preset="fast")
    result = est.estimate(scene["depth"], scene["camera"], T_world_cam=scene["T_world_cam"])
    for d in result.detections:
        print(d.T_cam_obj, d.extents)
"""

from ._pose6d import *  # noqa: F401,F403 (the bindings are the package's API)
from ._pose6d import __doc__ as _extension_doc  # noqa: F401
from ._bop import estimate_bop  # noqa: F401
from ._open3d import from_open3d, to_open3d  # noqa: F401

__version__ = "0.1.0"
