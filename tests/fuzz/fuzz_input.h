#pragma once
/// @file
/// What the fuzz targets share: reading an input's bytes, and reporting a finding.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

namespace rubble::fuzz
{
/// The input, read front to back; missing bytes read as 0.
struct Bytes
{
  const std::uint8_t* data;
  std::size_t size;
  std::size_t at = 0;
  unsigned byte() { return at < size ? data[at++] : 0u; }
  /// 16 bits, high byte first.
  unsigned word()
  {
    const unsigned hi = byte(), lo = byte();
    return (hi << 8) | lo;
  }
  /// 16 bits as a fraction in [0, 1).
  double unit() { return static_cast<double>(word()) / 65536.0; }
  /// 16 bits as a coordinate in [-1, 1) x scale.
  double coordinate(double scale) { return (static_cast<double>(word()) / 32768.0 - 1.0) * scale; }
};

/// Reports a finding and aborts (libFuzzer and the replaying main both stop on it).
[[noreturn]] inline void finding(const char* what, double a, double b)
{
  std::fprintf(stderr, "finding: %s (%.17g, %.17g)\n", what, a, b);
  std::abort();
}
} // namespace rubble::fuzz
