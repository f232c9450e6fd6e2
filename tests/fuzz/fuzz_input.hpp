#pragma once
// Turns a fuzzer's bytes into typed values (what clang's FuzzedDataProvider
// does, but header-only C++17 so the corpus-replay build compiles with gcc
// too). Reads from the front; past the end every value is 0 / empty, so any
// byte string is a valid input.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace swarmsight::fuzz {

class FuzzInput {
 public:
  FuzzInput(const std::uint8_t* data, std::size_t size) : p_(data), n_(size) {}

  std::size_t remaining() const { return n_; }
  bool empty() const { return n_ == 0; }

  template <class T>
  T raw() {
    T v{};
    const std::size_t k = n_ < sizeof(T) ? n_ : sizeof(T);
    if (k) std::memcpy(&v, p_, k);
    p_ += k;
    n_ -= k;
    return v;
  }
  std::uint8_t u8() { return raw<std::uint8_t>(); }
  bool flag() { return (u8() & 1) != 0; }
  /// An integer in [lo, hi] (inclusive).
  template <class T>
  T range(T lo, T hi) {
    const std::uint64_t span = static_cast<std::uint64_t>(hi) - static_cast<std::uint64_t>(lo);
    const std::uint64_t r = raw<std::uint64_t>();
    if (span == std::numeric_limits<std::uint64_t>::max()) return static_cast<T>(r);
    return static_cast<T>(static_cast<std::uint64_t>(lo) + r % (span + 1));
  }
  /// Any double: mostly "interesting" ones (small, NaN, ±inf, huge, tiny), or raw bits.
  double number() {
    switch (u8() % 8) {
      case 0: return raw<double>();  // any bit pattern: NaN payloads, denormals, ±0
      case 1: {
        static const double special[] = {0.0, -0.0, 1.0, -1.0, std::numeric_limits<double>::quiet_NaN(),
                                         std::numeric_limits<double>::infinity(),
                                         -std::numeric_limits<double>::infinity(), 1e300, -1e300, 1e-300,
                                         std::numeric_limits<double>::max(), std::numeric_limits<double>::lowest(),
                                         std::numeric_limits<double>::denorm_min(), 9.2233720368547758e18};
        return special[u8() % (sizeof(special) / sizeof(special[0]))];
      }
      default: return static_cast<double>(raw<std::int16_t>()) / 64.0;  // [-512, 512) in 1/64 steps
    }
  }
  std::string string(std::size_t max_len) {
    const std::size_t len = range<std::size_t>(0, max_len);
    const std::size_t k = len < n_ ? len : n_;
    std::string s(reinterpret_cast<const char*>(p_), k);
    p_ += k;
    n_ -= k;
    return s;
  }
  /// The rest of the input.
  std::vector<std::uint8_t> rest() {
    std::vector<std::uint8_t> v(p_, p_ + n_);
    p_ += n_;
    n_ = 0;
    return v;
  }

 private:
  const std::uint8_t* p_;
  std::size_t n_;
};

}  // namespace swarmsight::fuzz
