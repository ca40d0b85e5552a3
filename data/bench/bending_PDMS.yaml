# SYNTHETIC metadata of bending_PDMS.lvm (scripts/make_bench_reference.py, seed 20161)
notes: 'SYNTHETIC; the test stops at 2.5 bar: beyond it the FEM did not converge (the
  wall balloons between turns) or the free tube bends past 300 deg and would touch
  itself'
material: PDMS
fiber_turns: 240
length_mm: 170.0
r_out_mm: 8.0
r_in_mm: 5.0
true_mu_Pa: 420000.0
instrument: 'synthetic: tip transition'
load_cell_capacity_N: 10.0
load_cell_noise_N: 0.01
steps:
  start: 0.5
  stop: 5.0
  step: 0.5
  unit: bar
test_id: PDMS-240-bending
stopped_at_bar: 2.5
column_map:
  Pressure (bar): pressure_bar
  Tip X (mm): tip_x_mm
  Tip Y (mm): tip_y_mm
