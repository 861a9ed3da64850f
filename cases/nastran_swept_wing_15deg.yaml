# The 15-degree swept-back wing of MSC Nastran's test problem PT145 (model D of NASA
# TN D-1824; deck cases/nastran/swept_wing_15deg.bdf, in inches and lbf): three normal
# modes, doublet-lattice aerodynamics at Mach 0.45 on one CAERO1 of 6 x 4 boxes with a
# beam spline, density 0.967 x RHOREF. MSC Nastran's KE-method flutter of this model:
# zero damping at about 152.6 m/s (6009 in/s), 140.8 Hz (docs/validation.md, "NASTRAN
# decks"; tests/verification/test_nastran_decks.py).
name: nastran_swept_wing_15deg
model: nastran
nastran:
  deck: nastran/swept_wing_15deg.bdf
  units: {length_m: 0.0254, force_n: 4.4482216152605}   # in, lbf (mass: lbf s^2/in)
  n_modes: 3                 # PARAM LMODES 3 of the published run
flight:
  mach: 0.45
  density: 1.1832690644732171        # 0.967 x 1.145e-7 lbf s^2/in^4, kg/m^3
  speeds: {start: 100.0, stop: 200.0, step: 2.0}
aero:
  symmetry: none                     # AERO without SYMXZ: an isolated wing
  reduced_frequencies: [0.0, 0.02, 0.05, 0.08, 0.1, 0.12, 0.14, 0.16, 0.18, 0.2, 0.25, 0.3, 0.4, 0.5, 0.7, 1.0]
