#pragma once
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/types/point_cloud.hpp"

// How a scan's points carry their own times, whatever the container (a ROS PointCloud2, a PCD file): the usual
// drivers' conventions, told apart by field name and type. Datatype codes are sensor_msgs/PointField's, which
// PCL's PCLPointField shares: INT8 1, UINT8 2, INT16 3, UINT16 4, INT32 5, UINT32 6, FLOAT32 7, FLOAT64 8.

namespace artslam {

enum class PointTimeField { kNone, kVelodyneTime, kOusterT, kHesaiTimestamp, kLivoxOffsetTime };
std::string_view to_string(PointTimeField f);

struct NamedField {
  std::string_view name;
  std::uint8_t datatype = 0;
};

struct PointTimeSpec {
  PointTimeField kind = PointTimeField::kNone;
  std::size_t field = 0;  // index of the field that holds the times
};
// The first field, in record order, that is one of the conventions (name and type both); none if there is none.
PointTimeSpec find_point_time_field(const std::vector<NamedField>& fields);

// A field's value as seconds from the stamp (absolute times, Hesai's, as they are: see anchor_point_times).
double point_time_seconds(PointTimeField kind, double value);
inline bool is_absolute(PointTimeField kind) { return kind == PointTimeField::kHesaiTimestamp; }

// Clouds whose file gives absolute point times but no stamp (a PCD of a Hesai scan): the reader keeps the times
// from their earliest, `origin`, and the caller who knows the scan's stamp moves them to it.
void anchor_point_times(PointCloud& cloud, double origin, double stamp);

}  // namespace artslam
