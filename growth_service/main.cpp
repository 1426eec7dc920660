// angio-growth: the growth service executable. Only translates messages: the work is in
// GrowthService (protocol layer) and GrowthModel (physics).
#include <exception>
#include <iostream>

#include "growth_service/growth_service.hpp"
#include "protocol/service_host.hpp"

int main(int argc, char** argv) {
  namespace protocol = angio::protocol;
  try {
    const auto options = protocol::parse_service_command_line(argc, argv, protocol::v1::GROWTH, "angio-growth");
    angio::growth::GrowthService service;
    return protocol::run_service(options, [&](const protocol::v1::Envelope& request, const auto&) {
      return service.handle(request);
    });
  } catch (const std::exception& e) {
    std::cerr << "angio-growth: " << e.what() << "\n";
    return 1;
  }
}
