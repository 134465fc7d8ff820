#pragma once
#include <cstdint>
#include <cstring>
#include <span>
#include <stdexcept>
#include <string>

// ROS 2's message serialisation: OMG CDR (XCDR1, and plain XCDR2 whose 8-byte values align to 4), little or
// big endian as the 4-byte encapsulation header says. Hand-written: Debian 12 packages no C++ CDR library
// (Fast-CDR and rosbag2 are not in it). Every read is bounds-checked and throws CdrError naming the field.

namespace artslam {

class CdrError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class CdrReader {
 public:
  // Reads the encapsulation header; throws CdrError for another representation (parameter lists, XCDR2 delimited).
  explicit CdrReader(std::span<const std::uint8_t> message);

  template <class T>
  T read(const char* field) {
    align(sizeof(T) > max_align_ ? max_align_ : sizeof(T));
    need(sizeof(T), field);
    std::uint8_t b[sizeof(T)];
    std::memcpy(b, data_.data() + at_, sizeof(T));
    if (swap_)
      for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    at_ += sizeof(T);
    T v;
    std::memcpy(&v, b, sizeof(T));
    return v;
  }
  std::string string(const char* field);
  // A sequence's length, checked against what is left (each element at least `min_element_size` bytes).
  std::uint32_t sequence(const char* field, std::size_t min_element_size);
  // A byte sequence's bytes, in place.
  std::span<const std::uint8_t> bytes(const char* field);
  std::size_t offset() const { return at_; }

 private:
  void align(std::size_t n) { at_ = 4 + (at_ - 4 + n - 1) / n * n; }
  void need(std::size_t n, const char* field) const;

  std::span<const std::uint8_t> data_;
  std::size_t at_ = 4;  // alignment counts from the end of the encapsulation header
  std::size_t max_align_ = 8;
  bool swap_ = false;
};

}  // namespace artslam
