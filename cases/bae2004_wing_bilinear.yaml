# Bilinear hinge, a = 0.1 (Bae, Inman & Lee 2004, Figs. 14-19): the free-play case with stiffness inside the gap.
# Fighter-type cantilever plate wing with a trailing-edge control surface (flaperon) whose
# actuator has free-play: the numerical example of Bae, Inman & Lee (2004), J. Fluids
# Struct. 19 (docs/references.md).
#
# Material and thickness are the study's (aluminium plate, 6 mm). The study does not
# dimension its planform; root and tip chord, semi-span, LE sweep, the control surface's
# span and chord fraction and the actuator fitting's width were fitted to every linear
# figure the study gives, on this case's aerodynamics (aero.richardson below: the GAF
# extrapolated from the 192-box grid and the 768 boxes nested in it), with
#     python scripts/fit_reference_wing.py --fine-grid richardson --targets all --rounds 2
# (space mapping, wide family; docs/structure.md, "Refit on the extrapolated aerodynamics"):
#     Table 1 (direct, K_theta = 400 N m/rad)  15.61  52.79  64.33  86.38 Hz
#                                       fitted +1.95  +0.24  +0.33  -0.16 %  (mesh 16 x 28)
#     Table 2 (K_theta = 1000 N m/rad, M 0.7, rho 1.23 kg/m^3)  196.9 m/s, 79.6 Hz;
#             p-k 196.36 m/s, 80.20 Hz (-0.3 %, +0.8 %)
#     Fig. 4 switches  20, 300 N m/rad;  fitted 19.7, 308
#     Fig. 5 minima    about 30 m/s, 20 Hz;  fitted 31.2 m/s, 15.6 Hz (the frequency is
#                      locked to the first bending mode: docs/structure.md)
#                      about 125 m/s, 60 Hz; fitted 121.0 m/s, 55.0 Hz
#                      (the fit's refined search in K; the flutter stage's 60-point sweep,
#                      docs/validation.md: 31.42 m/s, 15.65 Hz and 120.7 m/s, 54.82 Hz)
name: bae2004_wing_bilinear
model: wing
structure:
  material: {youngs_modulus: 72.0e+9, density: 2800.0, poisson: 0.33}
  thickness: 0.006
  planform:
    root_chord: 0.7047      # m
    tip_chord: 0.2293       # m
    semi_span: 0.6415       # m
    le_sweep_deg: 24.838
  control_surface:
    span_start: 0.0326      # fraction of the semi-span
    span_end: 0.6148
    chord_fraction: 0.1754  # of the local chord
    actuator_span: 0.127    # actuator fitting: 12.7 % of the control-surface span at its root
  mesh: {chordwise: 16, spanwise: 28}
  n_modes: 8                # fictitious-mass modes (the study keeps 8)
hinge:
  stiffness: 3000.0         # K_theta, N m/rad (the study's nonlinear example)
  freeplay_deg: 0.125       # delta, half gap
  stiffness_ratio: 0.1      # bilinear: in-gap stiffness 0.1 x 3000 N m/rad
aero:
  richardson: {}            # grid-converged GAF (docs/aero.md, grid study): refinement 2, order 1
flight:
  mach: 0.7
  density: 1.23
  speeds: {start: 10.0, stop: 300.0, step: 5.0}   # to above the linear flutter speed (~276 m/s at K_theta = 3000)
branches:
  seeds:                    # LCO 3's isola at 210 m/s (2.01 delta, 80.8 Hz), which no describing-function family reaches
    - {speed: 210.0, theta0_over_delta: 2.0}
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
