#include "protocol/version.hpp"

#include "protocol/envelope.hpp"
#include "protocol/trace.hpp"

namespace angio::protocol {

std::string version_line(const std::string& program) {
  const std::string build = build_id();
  return program + " " + build.substr(0, build.find('+')) + " (build " + build + ", protocol v" +
         std::to_string(kProtocolVersion) + ")";
}

}  // namespace angio::protocol
