#include "core/io/cdr.hpp"

#include <bit>
#include <cstdio>

namespace artslam {

CdrReader::CdrReader(std::span<const std::uint8_t> message) : data_(message) {
  if (data_.size() < 4) throw CdrError("shorter than the 4-byte CDR encapsulation header");
  // Representation identifier (big endian): 0x0000 CDR_BE, 0x0001 CDR_LE, 0x0006 PLAIN_CDR2_BE, 0x0007 PLAIN_CDR2_LE.
  const unsigned id = (unsigned{data_[0]} << 8) | data_[1];
  bool little;
  switch (id) {
    case 0x0000: little = false; break;
    case 0x0001: little = true; break;
    case 0x0006: little = false, max_align_ = 4; break;
    case 0x0007: little = true, max_align_ = 4; break;
    default: {
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%04x", id);
      throw CdrError(std::string("CDR representation ") + hex + " is not read (plain CDR or XCDR2 only)");
    }
  }
  swap_ = little != (std::endian::native == std::endian::little);
}

void CdrReader::need(std::size_t n, const char* field) const {
  if (at_ > data_.size() || data_.size() - at_ < n)
    throw CdrError(std::string("message ends inside ") + field + " (" + std::to_string(n) + " bytes at offset " +
                   std::to_string(at_) + " of " + std::to_string(data_.size()) + ")");
}

std::string CdrReader::string(const char* field) {
  const auto n = read<std::uint32_t>(field);
  need(n, field);
  // The length counts the terminating NUL (a writer that leaves it out is read too).
  std::size_t len = n;
  if (len > 0 && data_[at_ + len - 1] == 0) --len;
  std::string s(reinterpret_cast<const char*>(data_.data() + at_), len);
  at_ += n;
  return s;
}

std::uint32_t CdrReader::sequence(const char* field, std::size_t min_element_size) {
  const auto n = read<std::uint32_t>(field);
  if (min_element_size > 0 && (data_.size() - at_) / min_element_size < n)
    throw CdrError(std::string(field) + ": " + std::to_string(n) + " elements do not fit in the " +
                   std::to_string(data_.size() - at_) + " bytes left");
  return n;
}

std::span<const std::uint8_t> CdrReader::bytes(const char* field) {
  const auto n = read<std::uint32_t>(field);
  need(n, field);
  const auto out = data_.subspan(at_, n);
  at_ += n;
  return out;
}

}  // namespace artslam
