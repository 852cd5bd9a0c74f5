"""The numpy array types of the core's annotations (one place, shared by every module)."""

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]    #: float array (metres, seconds, joules: see each use)
IntArray = NDArray[np.int64]        #: int64 array (cell indices, counts)
Int32Array = NDArray[np.int32]      #: int32 array (the map's cell tables, zone labels)
Int16Array = NDArray[np.int16]      #: int16 array (nav2 OccupancyGrid values)
BoolArray = NDArray[np.bool_]       #: bool array (masks)
