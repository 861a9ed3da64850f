# Bilinear hinge, a = 0.1 (Bae, Inman & Lee 2004, Figs. 14-19): the free-play case with stiffness inside the gap.
# Fighter-type cantilever plate wing with a trailing-edge control surface (flaperon) whose
# actuator has free-play: the numerical example of Bae, Inman & Lee (2004), J. Fluids
# Struct. 19 (docs/references.md).
#
# Material and thickness are the study's (aluminium plate, 6 mm). The study does not
# dimension its planform; its dimensions (root/tip chord, semi-span, LE sweep, control-
# surface span and chord fraction; not material, thickness, mesh or actuator) were found with
#     python scripts/fit_reference_wing.py --start-table1   (scipy least_squares, fixed start)
# fitting BOTH the DIRECT finite-element frequencies at K_theta = 400 N m/rad (Table 1, first
# four, in the study's order) and the linear flutter at K_theta = 1000 N m/rad, M 0.7,
# rho 1.23 kg/m^3 (Table 2; p-k on the tabulated doublet-lattice GAF of this case's aero
# settings, the first torsion - second bending coalescence):
#     Table 1 target  15.61  52.79  64.33  86.38 Hz
#             fitted  15.623 51.392 66.009 85.436 Hz (+0.08 -2.65 +2.61 -1.09 %; mesh 16 x 28)
#     first bending, first torsion, torsion-flapping, second bending (identified
#     automatically: lco_continuation.structure.character)
#     Table 2 target  196.9 m/s, 79.6 Hz;  p-k 200.97 m/s, 79.42 Hz (+2.1 %, -0.2 %)
#     (the bending-torsion crossing near 30 Hz is at 276 m/s); root locus after the RFA:
#     docs/structure.md, "Reference wing fit".
# The LE sweep (10.05 deg) and the control surface (0.05-0.65 semi-span) ended at or near
# the fit's bounds (10 deg, 0.05, 0.60 of span). Prediction, not fitted: the flap-dominated
# mode changes index at K_theta = 21.6 (1st -> 2nd mode), 337 (2nd -> 3rd) and
# 667 N m/rad (3rd -> 4th); the study's Fig. 4: near 20 and 300 N m/rad.
name: bae2004_wing_bilinear
model: wing
structure:
  material: {youngs_modulus: 72.0e+9, density: 2800.0, poisson: 0.33}
  thickness: 0.006
  planform:
    root_chord: 0.6261      # m
    tip_chord: 0.2371       # m
    semi_span: 0.6377       # m
    le_sweep_deg: 10.051
  control_surface:
    span_start: 0.0500      # fraction of the semi-span
    span_end: 0.6497
    chord_fraction: 0.2093  # of the local chord
    actuator_span: 0.2      # actuator fitting: 20 % of the control-surface span at its root
  mesh: {chordwise: 16, spanwise: 28}
  n_modes: 8                # fictitious-mass modes (the study keeps 8)
hinge:
  stiffness: 3000.0         # K_theta, N m/rad (the study's nonlinear example)
  freeplay_deg: 0.125       # delta, half gap
  stiffness_ratio: 0.1      # bilinear: in-gap stiffness 0.1 x 3000 N m/rad
flight:
  mach: 0.7
  density: 1.23
  speeds: {start: 10.0, stop: 300.0, step: 5.0}   # to above the linear flutter speed (~276 m/s at K_theta = 3000)
simulate:                   # the study's quoted time responses, a = 0.1 (Bae, Inman & Lee 2004, Figs. 14-19)
  - {speed: 150.0, theta0_over_delta: 1.0, duration: 2.0}   # LCO 2, about 60 Hz, for 125-175 m/s regardless of theta0
  - {speed: 150.0, theta0_over_delta: 3.0, duration: 2.0}   # the same
  - {speed: 180.0, theta0_over_delta: 2.0, duration: 2.0}   # no LCO at 175-185 m/s: a lightly damped decay
  - {speed: 200.0, theta0_over_delta: 1.1, duration: 2.0}   # below the LCO 3 threshold theta0/delta = 1.21
  - {speed: 200.0, theta0_over_delta: 1.3, duration: 2.0}   # above it: LCO 3
  - {speed: 230.0, theta0_over_delta: 0.5, duration: 2.0}   # LCO 3 for every initial amplitude
  - {speed: 230.0, theta0_over_delta: 3.0, duration: 2.0}   # the same
map:
  speeds: {start: 20.0, stop: 250.0, step: 10.0}
  theta0_over_delta: [0.5, 1.0, 2.0, 3.0, 4.0]
  duration: 2.0
