# A cantilever aluminium plate wing with a trailing-edge flap, read from the NASTRAN deck
# cases/nastran/plate_flap.bdf (hand-written: 0.3 m chord, 0.6 m semi-span, 3 mm, flap
# of 25 % chord over 0.15-0.45 m span on RBE2 hinge joints, CELAS2 9001 the actuator
# spring, four CAERO1 panels with SPLINE1/SPLINE4 infinite-plate splines; docs/nastran.md).
# The hinge spring's stiffness in the deck (100 N m/rad) is replaced by hinge.stiffness,
# with free-play.
name: nastran_plate_flap
model: nastran
nastran:
  deck: nastran/plate_flap.bdf       # relative to this file; SI units
  hinge: {element: 9001}             # theta = R2(531) - R2(34): flap trailing edge down
  n_modes: 8
hinge:
  stiffness: 30.0                    # K_theta, N m/rad
  freeplay_deg: 0.5
  stiffness_ratio: 0.0
flight:
  mach: 0.3
  density: 1.225
  speeds: {start: 5.0, stop: 80.0, step: 2.5}
aero:
  reduced_frequencies: [0.0, 0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.6, 0.8, 1.0, 1.4, 2.0]
simulate:
  - {speed: 30.0, theta0_over_delta: 2.0, duration: 1.0}
map:
  speeds: {start: 10.0, stop: 60.0, step: 10.0}
  theta0_over_delta: [1.0, 3.0]
  duration: 1.0
