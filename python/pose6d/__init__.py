"""pose6d: 6-DoF object poses from RGB-D frames on a CPU.

The compiled extension ``pose6d._pose6d`` holds the bindings of the C++ library; this package
re-exports them (``estimate_bop`` is the library's dataset run, the one ``pose6d estimate`` makes)
and adds what is Python's own: Open3D conversions and ``pose6d.dask`` (a dataset run on a Dask
cluster, imported on demand: ``import pose6d.dask``).

    import pose6d
    scene = pose6d.make_box_scene()
    est = pose6d.Estimator("locate", preset="fast")
    result = est.estimate(scene["depth"], scene["camera"], T_world_cam=scene["T_world_cam"])
    for d in result.detections:
        print(d.T_cam_obj, d.extents)
"""

from ._pose6d import *  # noqa: F401,F403 (the bindings are the package's API)
from ._pose6d import __doc__ as _extension_doc  # noqa: F401
from ._open3d import from_open3d, to_open3d  # noqa: F401

__version__ = "0.1.0"
