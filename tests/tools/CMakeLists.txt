# The Python tools, run against the fake services (Debian's python3 with python3-yaml and
# python3-matplotlib: PATH's python3 may be another one).
add_test(NAME StudyDriver.TablesResumesAndReportsFailures
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/study_test.py
          study=${PROJECT_SOURCE_DIR}/tools/study.py angio_run=$<TARGET_FILE:angio-run>
          fake=$<TARGET_FILE:angio_fake_service> configs=${PROJECT_SOURCE_DIR}/configs)
set_tests_properties(StudyDriver.TablesResumesAndReportsFailures PROPERTIES LABELS e2e TIMEOUT 300)
