"""Unsteady aerodynamics of the wing: panel grid, vortex-lattice, doublet-lattice and
doublet-hybrid AIC, generalized aerodynamic forces.

- :mod:`.panels` the boxes (:class:`PanelGrid`, :func:`wing_panels`)
- :mod:`.vlm` steady horseshoe vortex lattice with Prandtl-Glauert compressibility
- :mod:`.kernel` Landahl's kernel, Desmarais's and Laschka's series
- :mod:`.spanwise` quartic / parabolic / doublet-point spanwise integration
- :mod:`.dlm` the oscillatory increment for a whole k table
- :mod:`.aic` :func:`aic`, :func:`aic_table` (:class:`AICTable`)
- :mod:`.gaf` downwash of mode shapes, generalized aerodynamic forces (:func:`gaf`)
- :mod:`.richardson` the GAF extrapolated from two nested grids
- :mod:`.peers` adapters to PanelAero (verification and benchmarks)
"""
from .aic import AICTable, aic, aic_table
from .gaf import GAF, ModalMotion, gaf, motion_from_functions, motion_from_structure
from .panels import BoxGeometry, PanelGrid, grid_for_case, refined_grid_for_case, wing_panels

__all__ = ["AICTable", "aic", "aic_table", "GAF", "ModalMotion", "gaf",
           "motion_from_functions", "motion_from_structure", "BoxGeometry", "PanelGrid",
           "grid_for_case", "refined_grid_for_case", "wing_panels"]
