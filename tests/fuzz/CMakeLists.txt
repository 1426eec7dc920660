# Fuzz harnesses (issue 14): mutated requests against the real services, mutated configs against
# angio-run --dry-run. On demand with their full counts (docs/protocol.md, "Fuzzing"); the default
# suite runs short versions: a small run's trace is recorded first (fixture), then 1,500 mutants
# for growth, 800 for mechanics (a real solve per valid one) and 150 mutated configs.
add_executable(angio-fuzz-messages message_fuzz.cpp)
target_link_libraries(angio-fuzz-messages PRIVATE angio::orchestrator CLI11::CLI11 nlohmann_json::nlohmann_json)

if(TARGET angio-growth AND TARGET angio-mechanics)
  set(fuzz_run ${CMAKE_CURRENT_BINARY_DIR}/fuzz-corpus)
  add_test(NAME Fuzz.RecordCorpus
    COMMAND $<TARGET_FILE:angio-run> ${PROJECT_SOURCE_DIR}/configs/small.yaml -q
            --set run.output_dir=${fuzz_run} --set run.trace=full
            --set run.end_time=6 --set run.checkpoint_interval=4
            --set mechanics.backend_properties.threads=1 --set mechanics.fibres.quadrature_points=20)
  set_tests_properties(Fuzz.RecordCorpus PROPERTIES FIXTURES_SETUP fuzz_corpus LABELS e2e TIMEOUT 120)
  add_test(NAME Fuzz.CleanCorpus COMMAND ${CMAKE_COMMAND} -E rm -rf ${fuzz_run})
  set_tests_properties(Fuzz.CleanCorpus PROPERTIES FIXTURES_SETUP fuzz_corpus_clean)
  set_tests_properties(Fuzz.RecordCorpus PROPERTIES FIXTURES_REQUIRED fuzz_corpus_clean)
  foreach(channel_count growth:1500 mechanics:800)
    string(REPLACE ":" ";" pair ${channel_count})
    list(GET pair 0 channel)
    list(GET pair 1 count)
    add_test(NAME Fuzz.Messages.${channel}
      COMMAND angio-fuzz-messages --service $<TARGET_FILE:angio-${channel}> --trace ${fuzz_run}/trace.pb
              --channel ${channel} --count ${count} --seed 1 --keep ${CMAKE_CURRENT_BINARY_DIR}/fuzz-${channel})
    set_tests_properties(Fuzz.Messages.${channel} PROPERTIES FIXTURES_REQUIRED fuzz_corpus LABELS e2e TIMEOUT 300)
  endforeach()
  # The harness sees what it is for: a service that aborts, and one that stops answering, at step 2.
  foreach(case "crash;killed by signal 6" "stop;no answer")
    list(GET case 0 what)
    list(GET case 1 expected)
    add_test(NAME Fuzz.Messages.Detects.${what}
      COMMAND angio-fuzz-messages --service $<TARGET_FILE:angio_fake_service> --service-arg=--role
              --service-arg=mechanics --service-arg=--${what}-at-step --service-arg=2 --trace ${fuzz_run}/trace.pb
              --channel mechanics --count 200 --silence 2 --keep ${CMAKE_CURRENT_BINARY_DIR}/fuzz-fake-${what})
    set_tests_properties(Fuzz.Messages.Detects.${what} PROPERTIES FIXTURES_REQUIRED fuzz_corpus LABELS e2e
                         TIMEOUT 120 PASS_REGULAR_EXPRESSION "FAILURE after [0-9]+ mutants: .*${expected}")
  endforeach()
endif()
add_test(NAME Fuzz.Configs
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/fuzz_configs.py --count 150 --seed 1
          --angio-run $<TARGET_FILE:angio-run>)
set_tests_properties(Fuzz.Configs PROPERTIES LABELS unit TIMEOUT 120)
# ... and the config harness calls a program that fails without a message a failure.
add_test(NAME Fuzz.Configs.DetectsASilentFailure
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/fuzz_configs.py --count 3 --seed 1 --angio-run /bin/false)
set_tests_properties(Fuzz.Configs.DetectsASilentFailure PROPERTIES LABELS unit TIMEOUT 60
                     PASS_REGULAR_EXPRESSION "FAILURE .*exit 1.*3 failures")
