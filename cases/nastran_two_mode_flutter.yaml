# A rigid wing on plunge and pitch springs (deck cases/nastran/two_mode_flutter.bdf, after
# pyNastran's example models/aero/2_mode_flutter): two modes, 2.667 and 10.628 Hz,
# doublet-lattice aerodynamics at Mach 0.5 on 20 x 5 boxes. MSC Nastran's PKNL run of
# this model crosses zero damping at density 0.4068 kg/m^3, 149.29 m/s, 6.22 Hz; this
# case is at that density (docs/validation.md, "NASTRAN decks";
# tests/verification/test_nastran_decks.py).
name: nastran_two_mode_flutter
model: nastran
nastran:
  deck: nastran/two_mode_flutter.bdf     # SI units
  n_modes: 2
flight:
  mach: 0.5
  density: 0.406775                      # kg/m^3, the published crossing's
  speeds: {start: 100.0, stop: 200.0, step: 2.0}
aero:
  symmetry: none                         # AERO/AEROS without SYMXZ: an isolated wing
  reduced_frequencies: [0.0, 0.02, 0.05, 0.08, 0.1, 0.12, 0.14, 0.16, 0.2, 0.25, 0.3, 0.4, 0.5, 0.7, 1.0]
rfa:
  n_lags: 4
