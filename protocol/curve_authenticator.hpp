#pragma once
// Client authentication for a CurveZMQ server: a ZAP handler (ZeroMQ RFC 27) that admits only the
// clients whose public keys are on an allow-list. Without it a CURVE server encrypts the link and
// proves its own identity, but admits any client that knows its (public) key.
//
// Call order: construct on the server socket's context *before* that socket binds, destroy after
// the socket has closed its connections (declare it after the socket). The handler runs in a
// thread of its own; rejected clients never get a session (their requests time out on their side)
// and each rejection is logged to stderr with the client's key.
#include <atomic>
#include <set>
#include <string>
#include <thread>

#include <zmq.hpp>

namespace angio::protocol {

class CurveAuthenticator {
 public:
  CurveAuthenticator(zmq::context_t& context, std::set<std::string> authorized_public_keys);
  ~CurveAuthenticator();
  CurveAuthenticator(const CurveAuthenticator&) = delete;
  CurveAuthenticator& operator=(const CurveAuthenticator&) = delete;

 private:
  void serve();

  zmq::socket_t socket_;
  std::set<std::string> authorized_;  // Z85, 40 characters each
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace angio::protocol
