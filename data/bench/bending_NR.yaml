# SYNTHETIC metadata of bending_NR.lvm (scripts/make_bench_reference.py, seed 20161)
notes: 'SYNTHETIC reference data, not a measurement: bending and force from the project''s
  FEM (actuator_design.fem, felupe; force: point stop switched on at the contact angle)'
material: NR
fiber_turns: 240
length_mm: 170.0
r_out_mm: 8.0
r_in_mm: 5.0
true_mu_Pa: 800000.0
instrument: 'synthetic: tip transition'
load_cell_capacity_N: 10.0
load_cell_noise_N: 0.01
steps:
  start: 0.5
  stop: 5.0
  step: 0.5
  unit: bar
test_id: NR-240-bending
column_map:
  Pressure (bar): pressure_bar
  Tip X (mm): tip_x_mm
  Tip Y (mm): tip_y_mm
