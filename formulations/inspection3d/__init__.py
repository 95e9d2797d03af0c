"""3D multi-goal inspection planning with covering spaces (thesis A5): :class:`Inspection3D`.

* :mod:`.scene` — triangle-mesh scenes and the city generator; :mod:`.tetra` — tetrahedral meshes of
  the free space (Kuhn voxels, TetGen optional); :mod:`.covering` — covering spaces (A5 Algorithms
  1–3); :mod:`.roadmap` — the PRM on centroids; :mod:`.occlusion` — the exact independent tests;
* :mod:`.model` — the model (compiles to :class:`solvers.forms.CoveringTourProblem`);
  :mod:`.graph_som` — A5's graph SOM; :mod:`.solution` — the path type and 3D plots.
"""

from .covering import CoveringSpaces, covering_space, covering_spaces
from .examples import scene_from_mesh_file, scene_to_mesh_file, suite_examples  # noqa: F401
from .graph_som import SOM_PARAMETERS
from .model import Inspection3D
from .roadmap import Roadmap, build_roadmap
from .scene import Scene, city_scene
from .solution import InspectionPath, plot_scene
from .tetra import TetMesh, tetgen_available, tetgen_mesh, voxel_mesh

__all__ = ["suite_examples", "Inspection3D", "InspectionPath", "Scene", "city_scene", "TetMesh", "voxel_mesh",
           "tetgen_mesh", "tetgen_available", "CoveringSpaces", "covering_space", "covering_spaces", "Roadmap",
           "build_roadmap", "plot_scene", "SOM_PARAMETERS", "scene_from_mesh_file", "scene_to_mesh_file"]
