#pragma once
#include <optional>
#include <span>
#include <vector>

#include "storage/blob_codec.hpp"
#include "storage/cloud_codec.hpp"
#include "storage/records.hpp"
#include "storage/session_repository.hpp"
#include "storage/sql.hpp"

// Keyframes: the keyframes row, its blobs (keyframe_data) and its map-frame box in the R*Tree
// (keyframe_bounds), always written together. Functions on one connection; the caller holds the lease and
// the transaction.

namespace artslam::storage {

// A keyframe with its blobs encoded, ready to write: made before the writer is taken, since encoding a
// cloud is the slow part (StoreError kInvalid for a missing keyframe or a non-finite pose).
struct EncodedKeyframe {
  std::uint64_t id = 0, scan_seq = 0;
  double stamp = 0, accum_distance = 0;
  Blob odom, optimized, cloud;
  std::optional<Blob> floor, imu, scan_context, odom_information;
  std::size_t points = 0;
  BBox local_bounds;
  Eigen::Isometry3d optimized_pose = Eigen::Isometry3d::Identity();
};
EncodedKeyframe encode_keyframe(const KeyframeRecord& record, const CloudCodecOptions& options);

void upsert_keyframes(SqlConnection& db, const SessionHead& session, std::span<const EncodedKeyframe> keyframes);
// kNotFound naming the keyframe when one is not stored.
void update_optimized(SqlConnection& db, const SessionHead& session, std::span<const KeyframePose> poses);

std::vector<KeyframeSummary> select_keyframe_summaries(SqlConnection& db, SessionId session);
std::optional<KeyframeRecord> select_keyframe(SqlConnection& db, SessionId session, std::uint64_t id);
std::vector<KeyframeRecord> select_keyframes(SqlConnection& db, SessionId session);

// The columns of a keyframe summary, for queries that join keyframes as `k` (region queries), and the
// reader of one row of them starting at column `first`.
inline constexpr std::string_view kSummaryColumns =
    "k.session_id, k.keyframe_id, k.scan_seq, k.stamp, k.accum_distance, k.odom, k.optimized, k.floor, k.points, "
    "k.min_x, k.min_y, k.min_z, k.max_x, k.max_y, k.max_z";
KeyframeSummary read_summary(SqlStatement& q, int first);

}  // namespace artslam::storage
