# The reference wing's planform (cases/bae2004_wing_freeplay.yaml) without a control
# surface: a clean aluminium plate wing, for comparison (the study: above about
# 3000 N m/rad the wing with control surface behaves like a clean wing; here the clean
# wing flutters at 312 m/s, the wing with its control surface at 3000 N m/rad at 275). No hinge:
# the fictitious-mass basis is the wing's normal modes and hinge_row is zero.
name: clean_wing
model: wing
structure:
  material: {youngs_modulus: 72.0e+9, density: 2800.0, poisson: 0.33}
  thickness: 0.006
  planform:
    root_chord: 0.7047
    tip_chord: 0.2293
    semi_span: 0.6415
    le_sweep_deg: 24.838
  mesh: {chordwise: 16, spanwise: 28}
  n_modes: 8
aero:
  richardson: {}            # the reference wing's grid-converged GAF (docs/aero.md)
flight:
  mach: 0.7
  density: 1.23
  speeds: {start: 10.0, stop: 350.0, step: 5.0}   # to above its bending-torsion flutter (about 312 m/s; the wing with its control surface at K_theta = 3000: about 275 m/s)
