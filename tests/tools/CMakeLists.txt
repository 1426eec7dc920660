# The Python tools, run by Debian's python3 (with python3-yaml, python3-matplotlib and Debian's
# snakemake: PATH's python3 may be another one).
add_test(NAME StudyDriver
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/study_test.py
          study=${PROJECT_SOURCE_DIR}/tools/study.py angio_run=$<TARGET_FILE:angio-run>
          fake=$<TARGET_FILE:angio_fake_service> configs=${PROJECT_SOURCE_DIR}/configs)
set_tests_properties(StudyDriver PROPERTIES LABELS e2e TIMEOUT 600)

# The real services: a 2-case × 2-seed study of configs/small.yaml, locally with two workers, and
# through a single-node Slurm cluster the test starts on loopback (label slurm: skipped with the
# reason where Slurm cannot start; tools/slurm_test.sh installs slurm-wlm and munge and runs it).
if(TARGET angio-growth AND TARGET angio-mechanics)
  set(study_small ${CMAKE_CURRENT_SOURCE_DIR}/study_cluster_test.py
      study=${PROJECT_SOURCE_DIR}/tools/study.py angio_run=$<TARGET_FILE:angio-run> configs=${PROJECT_SOURCE_DIR}/configs)
  add_test(NAME StudySmall.LocalTwoWorkers COMMAND /usr/bin/python3 ${study_small} StudySmall.test_local_two_workers)
  set_tests_properties(StudySmall.LocalTwoWorkers PROPERTIES LABELS e2e TIMEOUT 600)
  add_test(NAME StudySmall.SlurmRequeueResumes
           COMMAND /usr/bin/python3 ${study_small} StudySmall.test_slurm_requeue_resumes_and_the_table_equals_the_local_one)
  set_tests_properties(StudySmall.SlurmRequeueResumes PROPERTIES LABELS slurm TIMEOUT 900
                       SKIP_REGULAR_EXPRESSION "skipped 'Slurm cannot start")
endif()

# tools/calibrate.py: the secant step and refusals (unit), and one calibration end to end on
# configs/small.yaml with the real services (2 seeds, 2 days, about 3 iterates + 1 prediction).
add_test(NAME Calibrate.SecantStep
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/calibrate_test.py
          calibrate=${PROJECT_SOURCE_DIR}/tools/calibrate.py angio_run=$<TARGET_FILE:angio-run>
          configs=${PROJECT_SOURCE_DIR}/configs SecantStep CalibrateSmall.test_a_bad_file_names_its_line)
set_tests_properties(Calibrate.SecantStep PROPERTIES LABELS unit TIMEOUT 120)
if(TARGET angio-growth AND TARGET angio-mechanics)
  add_test(NAME Calibrate.EndToEnd
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/calibrate_test.py
            calibrate=${PROJECT_SOURCE_DIR}/tools/calibrate.py angio_run=$<TARGET_FILE:angio-run>
            configs=${PROJECT_SOURCE_DIR}/configs CalibrateSmall.test_end_to_end_hits_the_target_within_the_seed_error)
  set_tests_properties(Calibrate.EndToEnd PROPERTIES LABELS e2e TIMEOUT 900)
endif()

# tools/convergence_report.py: bands and Welch changes against scipy, the observed order of a
# first-order series, and the refusals.
add_test(NAME ConvergenceReport
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/convergence_report_test.py
          report=${PROJECT_SOURCE_DIR}/tools/convergence_report.py)
set_tests_properties(ConvergenceReport PROPERTIES LABELS unit TIMEOUT 120)

# tools/model_error.py: paired shifts against scipy's paired t-test, resolved and unresolved
# shifts, the alignment bin that moved, and the refusals.
add_test(NAME ModelError
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/model_error_test.py
          tool=${PROJECT_SOURCE_DIR}/tools/model_error.py)
set_tests_properties(ModelError PROPERTIES LABELS unit TIMEOUT 120)

# --version and usage errors on every executable (issue 15).
if(TARGET angio-growth AND TARGET angio-mechanics)
  add_test(NAME CliHabits
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli_habits_test.py bin=$<TARGET_FILE_DIR:angio-run>)
  set_tests_properties(CliHabits PROPERTIES LABELS unit TIMEOUT 60)
endif()

# The Python trace reader (python/angiocosim) on a real run and on damaged copies (issue 15).
if(TARGET angio-growth AND TARGET angio-mechanics)
  add_test(NAME PythonTraceReader
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python_trace_test.py pythonpath=${PROJECT_BINARY_DIR}/python
            angio_run=$<TARGET_FILE:angio-run> angio_trace=$<TARGET_FILE:angio-trace> configs=${PROJECT_SOURCE_DIR}/configs)
  set_tests_properties(PythonTraceReader PROPERTIES LABELS e2e TIMEOUT 120)
endif()

# cmake --install --prefix as a non-root user gives a working angio-run (issue 15).
if(TARGET angio-growth AND TARGET angio-mechanics)
  add_test(NAME Install.PrefixAsAnUnprivilegedUser COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(Install.PrefixAsAnUnprivilegedUser PROPERTIES LABELS e2e TIMEOUT 300)
endif()

# tools/plot_run.py on synthetic runs: one, overlaid, a band, a running one, and a refusal.
add_test(NAME PlotRun COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/plot_run_test.py plot=${PROJECT_SOURCE_DIR}/tools/plot_run.py)
set_tests_properties(PlotRun PROPERTIES LABELS unit TIMEOUT 120)

# The docs' command examples: angio-run lines dry-run, study lines dry-run, tools answer --help.
if(TARGET angio-growth AND TARGET angio-mechanics)
  add_test(NAME DocsCommands COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/docs_commands_test.py
           root=${PROJECT_SOURCE_DIR} bin=$<TARGET_FILE_DIR:angio-run>)
  set_tests_properties(DocsCommands PROPERTIES LABELS unit TIMEOUT 300)
endif()

# A run's ParaView series read by VTK's own readers (python3-vtk9): times, arrays, E = ½(FᵀF − I).
if(TARGET angio-growth AND TARGET angio-mechanics)
  add_test(NAME VtkReadsTheRun COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/vtk_reader_test.py
           angio_run=$<TARGET_FILE:angio-run> configs=${PROJECT_SOURCE_DIR}/configs)
  set_tests_properties(VtkReadsTheRun PROPERTIES LABELS e2e TIMEOUT 120)
  # ParaView itself (pvbatch under xvfb-run) reads the series and draws the full gel
  # (tools/full_gel_figure.py); skipped with the reason where ParaView is not installed
  # (tools/paraview_check.sh installs it and runs this test).
  add_test(NAME ParaViewFullGelFigure COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/paraview_figure_test.py
           angio_run=$<TARGET_FILE:angio-run> configs=${PROJECT_SOURCE_DIR}/configs
           figure=${PROJECT_SOURCE_DIR}/tools/full_gel_figure.py)
  set_tests_properties(ParaViewFullGelFigure PROPERTIES LABELS "e2e;paraview" TIMEOUT 600 SKIP_REGULAR_EXPRESSION "skipped")
endif()

# The built-in box and the same box from .feb (4.0, 2.5) and .msh files: identical traces.
if(TARGET angio-growth AND TARGET angio-mechanics)
  add_test(NAME MeshImport.SameRunAsTheBuiltInBox
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/mesh_import_test.py
           angio_run=$<TARGET_FILE:angio-run> angio_trace=$<TARGET_FILE:angio-trace>
           configs=${PROJECT_SOURCE_DIR}/configs box_mesh=${PROJECT_SOURCE_DIR}/tools/box_mesh.py)
  set_tests_properties(MeshImport.SameRunAsTheBuiltInBox PROPERTIES LABELS e2e TIMEOUT 300)
  # The scenes beyond a box (docs/scenes.md): the disc and the anchored strip to day 2, their probes.
  add_test(NAME Scenes.RunWithTheirProbes COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scenes_test.py
           angio_run=$<TARGET_FILE:angio-run> configs=${PROJECT_SOURCE_DIR}/configs
           scene_symmetry=${PROJECT_SOURCE_DIR}/tools/scene_symmetry.py)
  set_tests_properties(Scenes.RunWithTheirProbes PROPERTIES LABELS e2e TIMEOUT 300)
  # Mechanics cost against error, path by path (docs/speed_accuracy.md), on the small scene.
  add_test(NAME SpeedAccuracy.PathByPath COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/speed_accuracy_test.py
           angio_run=$<TARGET_FILE:angio-run> configs=${PROJECT_SOURCE_DIR}/configs
           tool=${PROJECT_SOURCE_DIR}/tools/speed_accuracy.py)
  set_tests_properties(SpeedAccuracy.PathByPath PROPERTIES LABELS e2e TIMEOUT 300)
endif()

# docs/model.md names every parameter the config accepts (issue 15).
add_test(NAME ModelDocCoversEveryParameter COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/model_doc_test.py
         angio_run=$<TARGET_FILE:angio-run> model=${PROJECT_SOURCE_DIR}/docs/model.md)
set_tests_properties(ModelDocCoversEveryParameter PROPERTIES LABELS unit TIMEOUT 60)

# x <-> y symmetry of the square gel through angio-run: 5 seeds and their mirror images, growth
# alone and coupled, to day 3 (22 runs, 122 s on an idle 2-core machine); path by path and by mirror pairs.
if(TARGET angio-growth AND TARGET angio-mechanics)
  add_test(NAME SquareGelSymmetry COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/square_gel_symmetry_test.py
           angio_run=$<TARGET_FILE:angio-run> configs=${PROJECT_SOURCE_DIR}/configs tools=${PROJECT_SOURCE_DIR}/tools)
  set_tests_properties(SquareGelSymmetry PROPERTIES LABELS e2e TIMEOUT 900 PROCESSORS 2)
endif()

# The build id is computed at build time (cmake/BuildId.cmake): clean, edited, untracked, no git.
add_test(NAME BuildId COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/build_id_test.sh ${PROJECT_SOURCE_DIR})
