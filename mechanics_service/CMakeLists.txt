# Mechanics service (issue 3). Sub-libraries, then the service library and executable.
add_subdirectory(active_stress)
