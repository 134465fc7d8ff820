#include "core/io/scan_source.hpp"

namespace artslam {

namespace {

class ScanFiles : public ScanSource {
 public:
  ScanFiles(std::vector<std::filesystem::path> files, std::vector<std::filesystem::path> times)
      : files_(std::move(files)), times_(std::move(times)) {}
  std::size_t size() const override { return files_.size(); }
  PointCloudPtr read(std::size_t i, CloudReadReport* report) const override {
    return times_.empty() ? read_cloud(files_.at(i), report) : read_kitti_bin(files_.at(i), times_.at(i), report);
  }
  std::string name(std::size_t i) const override { return files_.at(i).string(); }
  std::size_t count_points(std::size_t i) const override { return artslam::count_points(files_.at(i)); }
  std::optional<std::filesystem::path> file(std::size_t i) const override { return files_.at(i); }

 private:
  std::vector<std::filesystem::path> files_, times_;
};

}  // namespace

ScanSourcePtr scan_files(std::vector<std::filesystem::path> files, std::vector<std::filesystem::path> point_times) {
  return std::make_shared<ScanFiles>(std::move(files), std::move(point_times));
}

}  // namespace artslam
