#pragma once
// What every executable prints for --version: one line naming the program, the build (release,
// git commit, build type: the same id the traces and summary.json record) and the protocol.
#include <string>

namespace angio::protocol {

// "angio-run 0.1.0 (build 0.1.0+0fe2bb0-Release, protocol v1)"
std::string version_line(const std::string& program);

}  // namespace angio::protocol
