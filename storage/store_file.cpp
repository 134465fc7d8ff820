#include "storage/store_file.hpp"

#include <array>
#include <cstring>
#include <fstream>
#include <string>

#include "storage/sqlite.hpp"

namespace artslam::storage {

namespace {

constexpr std::size_t kHeaderBytes = 100;
constexpr char kMagic[] = "SQLite format 3";  // 16 bytes with its terminating NUL

std::uint32_t be16(const unsigned char* p) { return (std::uint32_t{p[0]} << 8) | p[1]; }
std::uint32_t be32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
}

[[noreturn]] void refuse(const std::filesystem::path& path, const std::string& why) {
  throw StoreError("'" + path.string() + "' is not a usable store: " + why, StoreErrc::kBadFile);
}

}  // namespace

SqliteHeader check_sqlite_file(const std::filesystem::path& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) refuse(path, "cannot read its size (" + ec.message() + ")");
  if (size == 0) refuse(path, "the file is empty (0 bytes); delete it to create a new store there");
  if (size < kHeaderBytes)
    refuse(path, "only " + std::to_string(size) + " bytes, too short for an SQLite header (100)");

  std::array<unsigned char, kHeaderBytes> h{};
  std::ifstream in(path, std::ios::binary);
  if (!in.read(reinterpret_cast<char*>(h.data()), h.size())) refuse(path, "cannot read its header");
  if (std::memcmp(h.data(), kMagic, sizeof kMagic) != 0) refuse(path, "not an SQLite database (no SQLite header)");

  SqliteHeader header;
  const std::uint32_t raw_page = be16(&h[16]);
  header.page_size = raw_page == 1 ? 65536u : raw_page;
  if (header.page_size < 512 || (header.page_size & (header.page_size - 1)) != 0)
    refuse(path, "damaged SQLite header (page size " + std::to_string(raw_page) + ")");
  header.wal = h[18] == 2 && h[19] == 2;
  // The in-header size is valid only when the change counter matches "version-valid-for" (§1.3.7).
  if (be32(&h[24]) == be32(&h[92])) header.pages = be32(&h[28]);
  header.user_version = be32(&h[60]);
  header.application_id = be32(&h[68]);

  if (size % header.page_size != 0)
    refuse(path, "truncated or damaged: " + std::to_string(size) + " bytes is not a whole number of " +
                     std::to_string(header.page_size) + "-byte pages");
  // After a crash the main file may lag the WAL (a checkpoint writes page 1 first), so the in-header size
  // is trusted only when no WAL file holds pages beside it.
  const auto wal_size = std::filesystem::file_size(path.string() + "-wal", ec);
  const bool wal_has_pages = !ec && wal_size > 0;
  const std::uint64_t expected = std::uint64_t{header.pages} * header.page_size;
  if (!wal_has_pages && header.pages > 0 && size < expected)
    refuse(path, "truncated: its header says " + std::to_string(header.pages) + " pages (" +
                     std::to_string(expected) + " bytes) but the file has " + std::to_string(size) + " bytes");
  return header;
}

}  // namespace artslam::storage
