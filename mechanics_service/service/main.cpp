// angio-mechanics: the mechanics service. `angio-mechanics --bind ENDPOINT` (see
// protocol/service_host.hpp for the shared flags).
#include <exception>
#include <iostream>

#include "mechanics_service/fe/sprout_field_source.hpp"
#include "mechanics_service/service/mechanics_handler.hpp"
#include "protocol/service_host.hpp"

int main(int argc, char** argv) {
  using namespace angio;
  try {
    const auto options = protocol::parse_service_command_line(argc, argv, protocol::v1::MECHANICS, "angio-mechanics");
    mechanics::MechanicsHandler handler(mechanics::sprout_field_factory());
    return protocol::run_service(options, [&](const protocol::v1::Envelope& request,
                                              const std::function<void(std::string)>&) {
      return handler.handle(request);
    });
  } catch (const std::exception& e) {
    std::cerr << "angio-mechanics: " << e.what() << "\n";
    return 1;
  }
}
