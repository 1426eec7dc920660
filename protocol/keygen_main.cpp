// angio-keygen PREFIX: a CurveZMQ key pair for a remote link, PREFIX.key (secret, mode 0600) and
// PREFIX.pub (public). A service takes --curve-secret-file PREFIX.key; whoever connects to it
// needs PREFIX.pub. The orchestrator's own pair is made the same way; its .pub goes into the
// service's --curve-authorized-keys list. Existing files are never overwritten.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <CLI/CLI.hpp>

#include "protocol/transport.hpp"
#include "protocol/version.hpp"

namespace {
bool write_new(const std::string& path, const std::string& text, mode_t mode) {
  // O_EXCL: a key file that exists is someone's key. The mode is set at creation, so the secret
  // is never readable by others, not even for a moment.
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL, mode);
  if (fd < 0) return false;
  std::FILE* f = ::fdopen(fd, "w");
  if (!f) return ::close(fd), false;
  const bool ok = std::fputs((text + "\n").c_str(), f) >= 0;
  return std::fclose(f) == 0 && ok;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"angio-keygen: make a CurveZMQ key pair PREFIX.key (secret) and PREFIX.pub"};
  std::string prefix;
  app.add_option("prefix", prefix, "path prefix of the two files")->required();
  app.set_version_flag("--version", [] { return angio::protocol::version_line("angio-keygen"); });
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // not CLI11's own codes
  }
  if (!angio::protocol::curve_available()) {
    std::cerr << "angio-keygen: this libzmq was built without CURVE\n";
    return 1;
  }
  const auto keys = angio::protocol::generate_curve_key_pair();
  for (const char* ext : {".key", ".pub"})
    if (std::filesystem::exists(prefix + ext)) {
      std::cerr << "angio-keygen: " << prefix << ext << " exists; not overwriting a key\n";
      return 1;
    }
  if (!write_new(prefix + ".key", keys.secret_key, 0600) || !write_new(prefix + ".pub", keys.public_key, 0644)) {
    std::cerr << "angio-keygen: cannot write " << prefix << ".key / .pub\n";
    return 1;
  }
  std::cout << prefix << ".key (secret) and " << prefix << ".pub (public): " << keys.public_key << "\n";
  return 0;
}
