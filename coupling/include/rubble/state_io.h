#pragma once
/// @file
/// The binary state of a run's objects, for checkpoints (issue 13). Each object writes what
/// it needs to continue bit for bit, in its own order, after a tag with its name and the
/// version of its layout, and reads it back in the same order. The bytes are for the same
/// build of rubble on the same machine (native byte order and type sizes): a checkpoint
/// file stores them with the version of the program that wrote them.
///
///     StateWriter w;
///     engine.save_state(w);            // ... and the other objects of the run
///     StateReader r(w.bytes());
///     other_engine.restore_state(r);   // an engine made from the same definition
///
/// A reader that meets another tag than the one expected, or runs out of bytes, throws
/// rubble::Error: a checkpoint of another version or a damaged file is refused, never read
/// as garbage.

#include "rubble/error.h"
#include "rubble/geometry/convex_polygon.h"
#include "rubble/particle_id.h"

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace rubble
{

namespace state_detail
{
/// A type written as its bytes: arithmetic types, enums, Eigen's fixed-size matrices of
/// doubles and particle ids (contiguous, no padding).
template <class T>
inline constexpr bool is_raw =
    std::is_arithmetic_v<T> || std::is_enum_v<T> || std::is_same_v<T, Vec2> ||
    std::is_same_v<T, Mat2> || std::is_same_v<T, ParticleId>;
} // namespace state_detail

class StateWriter
{
public:
  /// The name and layout version of what follows (checked by StateReader::expect).
  void tag(std::string_view name) { put(std::string(name)); }

  template <class T>
  void put(const T& v)
  {
    if constexpr (state_detail::is_raw<T>)
      append(&v, sizeof(T));
    else if constexpr (std::is_same_v<T, Box2>)
    {
      put(v.lower);
      put(v.upper);
    }
    else if constexpr (std::is_same_v<T, std::string>)
    {
      put(static_cast<std::uint64_t>(v.size()));
      append(v.data(), v.size());
    }
    else
      static_assert(sizeof(T) == 0, "no state layout for this type: write its fields");
  }

  template <class T>
  void put(const std::vector<T>& v)
  {
    put(static_cast<std::uint64_t>(v.size()));
    if constexpr (state_detail::is_raw<T>)
      append(v.data(), v.size() * sizeof(T));
    else
      for (const T& x : v)
        put(x);
  }

  const std::vector<unsigned char>& bytes() const { return bytes_; }

private:
  void append(const void* p, std::size_t n)
  {
    const auto* c = static_cast<const unsigned char*>(p);
    bytes_.insert(bytes_.end(), c, c + n);
  }
  std::vector<unsigned char> bytes_;
};

class StateReader
{
public:
  explicit StateReader(const std::vector<unsigned char>& bytes) : bytes_(bytes) {}

  /// Reads a tag and throws rubble::Error unless it is `name`.
  void expect(std::string_view name)
  {
    std::string got;
    get(got);
    if (got != name)
      throw Error("the checkpoint holds '" + got + "' where '" + std::string(name) +
                      "' was expected (written by another version of rubble, or damaged)",
                  "start the run again from its scene", "checkpoint");
  }

  template <class T>
  void get(T& v)
  {
    if constexpr (state_detail::is_raw<T>)
      take(&v, sizeof(T));
    else if constexpr (std::is_same_v<T, Box2>)
    {
      get(v.lower);
      get(v.upper);
    }
    else if constexpr (std::is_same_v<T, std::string>)
    {
      const std::size_t n = size(1);
      v.assign(reinterpret_cast<const char*>(bytes_.data() + at_), n);
      at_ += n;
    }
    else
      static_assert(sizeof(T) == 0, "no state layout for this type: read its fields");
  }

  template <class T>
  void get(std::vector<T>& v)
  {
    const std::size_t n = size(state_detail::is_raw<T> ? sizeof(T) : 1);
    v.resize(n);
    if constexpr (state_detail::is_raw<T>)
      take(v.data(), n * sizeof(T));
    else
      for (T& x : v)
        get(x);
  }

  /// True when every byte has been read.
  bool done() const { return at_ == bytes_.size(); }

private:
  /// A count, checked against the bytes left (each element takes at least `element` bytes).
  std::size_t size(std::size_t element)
  {
    std::uint64_t n = 0;
    take(&n, sizeof(n));
    if (n > (bytes_.size() - at_) / element)
      throw truncated();
    return static_cast<std::size_t>(n);
  }
  void take(void* p, std::size_t n)
  {
    if (n > bytes_.size() - at_)
      throw truncated();
    if (n > 0)
      std::memcpy(p, bytes_.data() + at_, n);
    at_ += n;
  }
  static Error truncated()
  {
    return Error("the checkpoint ends before the state it should hold (a damaged or "
                 "truncated file)",
                 "start the run again from its scene", "checkpoint");
  }
  const std::vector<unsigned char>& bytes_;
  std::size_t at_ = 0;
};

} // namespace rubble
