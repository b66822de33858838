from ._pose6d import *  # noqa: F401,F403
from ._open3d import from_open3d as from_open3d, to_open3d as to_open3d

__version__: str
