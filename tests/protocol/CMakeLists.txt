angio_add_test(protocol_tests
  SOURCES messages_test.cpp transport_test.cpp trace_test.cpp defaults_test.cpp
  LIBS angio::protocol)
