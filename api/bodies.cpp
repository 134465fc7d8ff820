#include "api/bodies.hpp"

#include <cctype>
#include <cmath>
#include <cstring>
#include <sstream>

#include "api/errors.hpp"
#include "api/validation.hpp"
#include "core/io/cloud_io.hpp"
#include "core/io/io_error.hpp"
#include "core/io/oxts.hpp"
#include "core/io/point_times.hpp"
#include "core/types/sensor_checks.hpp"

namespace artslam::api {

bool media_type_is(const std::string& content_type, const char* type) {
  std::string base = content_type.substr(0, content_type.find(';'));
  while (!base.empty() && std::isspace(static_cast<unsigned char>(base.back()))) base.pop_back();
  for (auto& c : base) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return base == type;
}

bool is_json_type(const std::string& content_type) { return media_type_is(content_type, "application/json"); }

CloudFormat scan_body_format(const std::string& content_type, const std::optional<std::string>& format_param) {
  if (format_param) return parse_cloud_format(*format_param);
  if (media_type_is(content_type, kKittiBinType)) return CloudFormat::kKittiBin;
  if (media_type_is(content_type, kPcdType)) return CloudFormat::kPcd;
  if (media_type_is(content_type, kCompactScanType)) return CloudFormat::kCompact;
  throw unsupported_media_type("a scan body must be sent as " + std::string(kKittiBinType) + ", " + kPcdType + " or " +
                               kCompactScanType + " (or name its format with ?format=bin|pcd|compact); got '" +
                               content_type + "'");
}

const char* scan_media_type(CloudFormat format) {
  switch (format) {
    case CloudFormat::kKittiBin: return kKittiBinType;
    case CloudFormat::kPcd: return kPcdType;
    case CloudFormat::kCompact: return kCompactScanType;
  }
  return kKittiBinType;
}

ScanUpload decode_scan_body(std::string_view body, CloudFormat format, std::uint64_t seq, double stamp) {
  const std::string name = "scan " + std::to_string(seq);
  CloudReadReport report;
  ScanUpload upload;
  upload.seq = seq;
  upload.stamp = stamp;
  upload.body_bytes = body.size();
  try {
    switch (format) {
      case CloudFormat::kKittiBin: upload.cloud = parse_kitti_bin(body, name, &report); break;
      case CloudFormat::kPcd: {
        auto cloud = parse_pcd(body, name, &report);
        if (report.time_origin) anchor_point_times(*cloud, *report.time_origin, stamp);
        upload.cloud = std::move(cloud);
        break;
      }
      case CloudFormat::kCompact: upload.cloud = decode_compact_scan(body, name); break;
    }
  } catch (const IoError& e) {
    throw bad_request(e.what());
  }
  upload.dropped_nonfinite = report.dropped_nonfinite;
  return upload;
}

Trajectory ground_truth_from_kitti_text(std::string_view body) {
  Trajectory truth;
  try {
    truth = parse_kitti_trajectory(body, "ground truth body");
  } catch (const IoError& e) {
    throw bad_request(e.what());
  }
  if (truth.poses.empty()) throw bad_request("the ground truth body holds no pose (one KITTI pose line per scan)");
  make_relative_to_first(truth);
  return truth;
}

namespace {

template <class T, class Convert, class Check>
std::vector<T> from_oxts_text(std::string_view body, Convert convert, Check check) {
  std::vector<T> out;
  std::istringstream in{std::string(body)};
  std::size_t line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream fields(line);
    std::string stamp_text;
    fields >> stamp_text;
    const std::string where = "OXTS body line " + std::to_string(line_no);
    double stamp = 0;
    try {
      stamp = parse_number(stamp_text, "stamp");
    } catch (const ApiError&) {
      throw bad_request(where + ": the first value must be the timestamp in seconds, not '" + stamp_text + "'");
    }
    std::string rest;
    std::getline(fields, rest);
    try {
      out.push_back(convert(parse_oxts_line(rest, "OXTS body", line_no), stamp));
    } catch (const IoError& e) {
      throw bad_request(e.what());
    }
    if (const auto problem = check(out.back())) throw bad_request(where + ": " + *problem);
  }
  return out;
}

}  // namespace

std::vector<GpsFix> gps_from_oxts_text(std::string_view body) {
  return from_oxts_text<GpsFix>(body, [](const OxtsRecord& r, double t) { return gps_fix_from_oxts(r, t); },
                                [](const GpsFix& f) { return gps_fix_problem(f); });
}

std::vector<ImuSample> imu_from_oxts_text(std::string_view body) {
  return from_oxts_text<ImuSample>(body, [](const OxtsRecord& r, double t) { return imu_sample_from_oxts(r, t); },
                                   [](const ImuSample& s) { return imu_sample_problem(s); });
}

std::string oxts_text_line(double stamp, const std::string& oxts_values) {
  std::ostringstream out;
  out.precision(17);
  out << stamp << ' ' << oxts_values << '\n';
  return out.str();
}

std::string pcd_binary_header(std::size_t points) {
  std::ostringstream header;
  header << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\n"
            "TYPE F F F F\nCOUNT 1 1 1 1\nWIDTH "
         << points << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << points << "\nDATA binary\n";
  return header.str();
}

std::string encode_pcd_binary(const PointCloud& cloud) {
  std::string out = pcd_binary_header(cloud.size());
  const std::size_t start = out.size();
  out.resize(start + 16 * cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const float rec[4] = {cloud.points[i].x(), cloud.points[i].y(), cloud.points[i].z(),
                          cloud.has_intensity() ? cloud.intensity[i] : 0.f};
    std::memcpy(out.data() + start + 16 * i, rec, sizeof rec);
  }
  return out;
}

}  // namespace artslam::api
