#include "protocol/transport.hpp"

#include <chrono>
#include <stdexcept>

#include <zmq.h>

namespace angio::protocol {

bool curve_available() { return zmq_has("curve") != 0; }

CurveKeyPair generate_curve_key_pair() {
  if (!curve_available()) throw std::runtime_error("this libzmq was built without CURVE security");
  char pub[41] = {}, sec[41] = {};
  if (zmq_curve_keypair(pub, sec) != 0) throw std::runtime_error("zmq_curve_keypair failed");
  return {pub, sec};
}

void check_endpoint(const std::string& endpoint) {
  auto starts = [&](const char* p) { return endpoint.rfind(p, 0) == 0; };
  if (starts("ipc://")) {
    if (endpoint.size() <= 6) throw std::invalid_argument("endpoint '" + endpoint + "': ipc needs a path");
    return;
  }
  if (starts("inproc://")) return;
  if (starts("tcp://")) {
    const auto colon = endpoint.rfind(':');
    if (colon == std::string::npos || colon < 6 || colon + 1 >= endpoint.size())
      throw std::invalid_argument("endpoint '" + endpoint + "': tcp needs HOST:PORT");
    return;
  }
  throw std::invalid_argument("endpoint '" + endpoint + "': use ipc://PATH or tcp://HOST:PORT");
}

bool is_loopback(const std::string& endpoint) {
  if (endpoint.rfind("ipc://", 0) == 0 || endpoint.rfind("inproc://", 0) == 0) return true;
  const std::string host = endpoint.substr(6, endpoint.rfind(':') - 6);
  return host == "localhost" || host == "[::1]" || host == "::1" || host.rfind("127.", 0) == 0;
}

double unix_now() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

}  // namespace angio::protocol
