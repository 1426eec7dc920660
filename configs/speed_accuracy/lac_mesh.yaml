# The mesh against the finest mesh, path by path (tools/speed_accuracy.py RUN --cases THIS, RUN a
# run of configs/lac.yaml on its 28×7×4 mesh). The reference and every case replay the run's own
# requests, each on its mesh: `angio-trace replay --remesh` carries each solve's φ and ρ over
# (exactly, for the nested 56×14×8). The numerics are the default's (the mesh is the knob), one
# thread everywhere; u is compared at the nodes a case shares with the reference, the box strains
# each on its own mesh.
reference: [backend_properties.threads=1]
reference_mesh: [56, 14, 8]
cases:
  - {name: 42×11×6, mesh: [42, 11, 6]}
  - {name: 28×7×4 (the paper's; the run's own mesh), mesh: [28, 7, 4]}
  - {name: 14×4×2, mesh: [14, 4, 2]}
