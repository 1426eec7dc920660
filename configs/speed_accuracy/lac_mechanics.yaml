# The mechanics settings of the LAC scene against the most accurate one, path by path
# (tools/speed_accuracy.py RUN, RUN a run of configs/lac.yaml). Each case's settings go on top of
# the reference's; one thread everywhere, so the costs compare.
reference:               # exact σ_A sum, the finest fibre rule, tight Newton tolerances
  - backend_properties.threads=1
  - backend_properties.active_stress_exact_sum=true
  - fibres.quadrature_points=2560
  - solver.residual_tolerance=1e-10
  - solver.displacement_tolerance=1e-8
cases:
  - name: default        # what configs/lac.yaml runs
    set: [backend_properties.active_stress_exact_sum=false, fibres.quadrature_points=640,
          solver.residual_tolerance=1e-8, solver.displacement_tolerance=1e-6]
  - {name: far field, set: [backend_properties.active_stress_exact_sum=false]}
  - name: far field, every source   # without the reach: the far cells of the whole gel
    set: [backend_properties.active_stress_exact_sum=false, backend_properties.active_stress_far_reach=0]
  - name: far field, reach 12/b
    set: [backend_properties.active_stress_exact_sum=false, backend_properties.active_stress_far_reach=12]
  - {name: cutoff 2800 µm, set: [active_stress.cutoff_radius=2800]}
  - {name: fibre rule 80, set: [fibres.quadrature_points=80]}
  - {name: fibre rule 320, set: [fibres.quadrature_points=320]}
  - {name: fibre rule 640, set: [fibres.quadrature_points=640]}
  - {name: tolerances 1e-8/1e-6, set: [solver.residual_tolerance=1e-8, solver.displacement_tolerance=1e-6]}
  - {name: tolerances 1e-6/1e-4, set: [solver.residual_tolerance=1e-6, solver.displacement_tolerance=1e-4]}
  - name: default, small strain
    set: [backend=small_strain, backend_properties.active_stress_exact_sum=false, fibres.quadrature_points=640,
          solver.residual_tolerance=1e-8, solver.displacement_tolerance=1e-6]
  - name: cheap          # far field, 80-point rule, loose tolerances
    set: [backend_properties.active_stress_exact_sum=false, fibres.quadrature_points=80,
          solver.residual_tolerance=1e-6, solver.displacement_tolerance=1e-4]
  # Combinations for the fidelity table (the cheaper side of the front)
  - name: far field, 320-point rule
    set: [backend_properties.active_stress_exact_sum=false, fibres.quadrature_points=320,
          solver.residual_tolerance=1e-8, solver.displacement_tolerance=1e-6]
  - name: far field reach 12, 320-point rule, 1e-6/1e-4
    set: [backend_properties.active_stress_exact_sum=false, backend_properties.active_stress_far_reach=12,
          fibres.quadrature_points=320, solver.residual_tolerance=1e-6, solver.displacement_tolerance=1e-4]
  - name: small strain, far field, 320-point rule
    set: [backend=small_strain, backend_properties.active_stress_exact_sum=false, fibres.quadrature_points=320,
          solver.residual_tolerance=1e-8, solver.displacement_tolerance=1e-6]
  - name: small strain, cheap
    set: [backend=small_strain, backend_properties.active_stress_exact_sum=false, backend_properties.active_stress_far_reach=12,
          fibres.quadrature_points=80, solver.residual_tolerance=1e-6, solver.displacement_tolerance=1e-4]
# How well the reference itself is known: a finer rule and tighter tolerances on top of it.
finer: [fibres.quadrature_points=5760, solver.residual_tolerance=1e-12, solver.displacement_tolerance=1e-10]
