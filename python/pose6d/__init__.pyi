from ._pose6d import *  # noqa: F401,F403
from ._bop import estimate_bop as estimate_bop
from ._open3d import from_open3d as from_open3d, to_open3d as to_open3d

__version__: str
