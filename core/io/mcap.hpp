#pragma once
#include <filesystem>

#include "core/io/bag_reader.hpp"

namespace artslam {

// An MCAP file (https://mcap.dev/spec, version 0) as a bag: its schemas and channels, its messages in file
// order, chunks uncompressed (zstd, lz4 frames, or none) and checked against their CRC. The summary's chunk
// index is used when the file has one; a file without it (a recorder that crashed) is read by a linear scan,
// and one cut short is read up to its last whole record, with a warning. Hand-written: Debian 12 packages no
// MCAP library. Throws IoError naming the file and the byte offset of what is wrong.
BagReaderPtr open_mcap(const std::filesystem::path& file);

}  // namespace artslam
