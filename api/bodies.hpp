#pragma once
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "api/scan_codec.hpp"
#include "api/types.hpp"
#include "core/io/trajectory_io.hpp"
#include "core/types/sensors.hpp"

// Request and response bodies that are not JSON: scan clouds, OXTS text, PCD answers.

namespace artslam::api {

inline constexpr const char* kKittiBinType = "application/x-kitti-bin";
inline constexpr const char* kPcdType = "application/x-pcd";
inline constexpr const char* kOxtsType = "text/x-oxts";
inline constexpr const char* kKittiPosesType = "text/x-kitti-poses";
inline constexpr const char* kSvgType = "image/svg+xml";

// The cloud format of a scan upload: the `format` query parameter if given, else the Content-Type
// (application/x-kitti-bin, application/x-pcd, application/x-artslam-scan). unsupported_media_type (415) otherwise.
CloudFormat scan_body_format(const std::string& content_type, const std::optional<std::string>& format_param);

// The media type a client sends a scan of `format` as.
const char* scan_media_type(CloudFormat format);

// Decodes the body with core's readers (validated as the file readers are); bad_request naming the seq
// and what is wrong. Non-finite points are dropped and counted.
ScanUpload decode_scan_body(std::string_view body, CloudFormat format, std::uint64_t seq, double stamp);

// OXTS text: one packet a line, the scan's timestamp (seconds) then the 30 OXTS values of KITTI raw
// (oxts/dataformat.txt). Blank lines and '#' comments are skipped. bad_request naming the line.
std::vector<GpsFix> gps_from_oxts_text(std::string_view body);
std::vector<ImuSample> imu_from_oxts_text(std::string_view body);
std::string oxts_text_line(double stamp, const std::string& oxts_values);  // what a client sends per packet

// A ground-truth body: KITTI pose lines (12 numbers, row-major 3x4), line i the pose of scan seq i, parsed
// by core's KITTI reader and made relative to the first pose. bad_request naming the line, or when the
// body holds no pose.
Trajectory ground_truth_from_kitti_text(std::string_view body);

// A binary PCD (float32 x y z intensity), the same layout core's write_pcd(kBinary) writes; its header alone
// (for a body streamed after it).
std::string encode_pcd_binary(const PointCloud& cloud);
std::string pcd_binary_header(std::size_t points);

bool is_json_type(const std::string& content_type);
bool media_type_is(const std::string& content_type, const char* type);  // ignores parameters (; charset=...)

}  // namespace artslam::api
