#include "protocol/curve_authenticator.hpp"

#include <iostream>
#include <vector>

#include <zmq_addon.hpp>

namespace angio::protocol {

CurveAuthenticator::CurveAuthenticator(zmq::context_t& context, std::set<std::string> authorized_public_keys)
    : socket_(context, zmq::socket_type::rep), authorized_(std::move(authorized_public_keys)) {
  socket_.set(zmq::sockopt::linger, 0);
  socket_.bind("inproc://zeromq.zap.01");  // the fixed ZAP endpoint libzmq asks
  thread_ = std::thread([this] { serve(); });
}

CurveAuthenticator::~CurveAuthenticator() {
  stop_ = true;
  thread_.join();
}

void CurveAuthenticator::serve() {
  zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
  while (!stop_) {
    if (zmq::poll(&item, 1, std::chrono::milliseconds(100)) == 0) continue;
    std::vector<zmq::message_t> request;
    if (!zmq::recv_multipart(socket_, std::back_inserter(request))) continue;
    // RFC 27: version, request id, domain, address, routing id, mechanism, credentials...
    std::string status = "400", text = "malformed ZAP request", user;
    if (request.size() >= 6 && request[0].to_string() == "1.0") {
      const std::string mechanism = request[5].to_string();
      if (mechanism == "CURVE" && request.size() >= 7 && request[6].size() == 32) {
        char z85[41] = {};
        zmq_z85_encode(z85, static_cast<const std::uint8_t*>(request[6].data()), 32);
        if (authorized_.count(z85)) {
          status = "200", text = "OK", user = z85;
        } else {
          text = "client key not authorised";
          std::cerr << "curve: refused a client from " << request[3].to_string() << " with key " << z85
                    << " (not in the authorised keys)\n";
        }
      } else {
        text = "only CURVE clients are accepted";
      }
    }
    const std::string id = request.size() >= 2 ? request[1].to_string() : std::string();
    std::vector<zmq::const_buffer> reply{zmq::str_buffer("1.0"), zmq::buffer(id), zmq::buffer(status),
                                         zmq::buffer(text), zmq::buffer(user), zmq::const_buffer()};
    zmq::send_multipart(socket_, reply);
  }
}

}  // namespace angio::protocol
