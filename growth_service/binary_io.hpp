#pragma once
// Little-endian binary writer/reader for checkpoints: doubles travel as their IEEE-754 bits, so a
// restored state is bit for bit the saved one. The reader checks every length against what is
// left and throws std::invalid_argument on truncated or corrupt input (never reads out of range).
#include <bit>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace angio::growth {

static_assert(std::endian::native == std::endian::little, "checkpoints assume a little-endian host");

class BinaryWriter {
 public:
  void reserve(std::size_t bytes) { out_.reserve(bytes); }
  void u64(std::uint64_t v) { raw(&v, 8); }
  void i64(std::int64_t v) { raw(&v, 8); }
  void f64(double v) { raw(&v, 8); }
  void string(const std::string& s) {
    u64(s.size());
    out_ += s;
  }
  void f64s(const std::vector<double>& v) {
    u64(v.size());
    if (!v.empty()) raw(v.data(), 8 * v.size());
  }
  const std::string& bytes() const { return out_; }

 private:
  void raw(const void* p, std::size_t n) { out_.append(static_cast<const char*>(p), n); }
  std::string out_;
};

class BinaryReader {
 public:
  explicit BinaryReader(const std::string& bytes) : in_(bytes) {}
  std::uint64_t u64() { std::uint64_t v; raw(&v, 8); return v; }
  std::int64_t i64() { std::int64_t v; raw(&v, 8); return v; }
  double f64() { double v; raw(&v, 8); return v; }
  // A count of items of at least `item_bytes` each: refuses counts the remaining bytes cannot hold.
  std::size_t count(std::size_t item_bytes) {
    const std::uint64_t n = u64();
    if (n > (in_.size() - pos_) / std::max<std::size_t>(item_bytes, 1))
      throw std::invalid_argument("checkpoint: truncated or corrupt (count too large)");
    return std::size_t(n);
  }
  std::string string() {
    const std::size_t n = count(1);
    std::string s = in_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  std::vector<double> f64s() {
    const std::size_t n = count(8);
    std::vector<double> v(n);
    if (n) raw(v.data(), 8 * n);
    return v;
  }
  bool done() const { return pos_ == in_.size(); }

 private:
  void raw(void* p, std::size_t n) {
    if (in_.size() - pos_ < n) throw std::invalid_argument("checkpoint: truncated");
    std::memcpy(p, in_.data() + pos_, n);
    pos_ += n;
  }
  const std::string& in_;
  std::size_t pos_ = 0;
};

}  // namespace angio::growth
