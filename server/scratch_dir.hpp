#pragma once
#include <filesystem>
#include <string>

namespace artslam::server {

// A fresh private folder (mkdtemp, mode 0700) for building one download with core's file writers, removed
// when it goes. Its name and the names of the files in it are the server's: nothing of a request reaches
// a path (issue 7, Safety).
class ScratchDir {
 public:
  explicit ScratchDir(const std::filesystem::path& parent);
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const char* name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

// The whole file as bytes (std::runtime_error naming it if unreadable).
std::string read_file_bytes(const std::filesystem::path& file);

}  // namespace artslam::server
