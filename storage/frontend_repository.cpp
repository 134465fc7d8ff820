#include "storage/frontend_repository.hpp"

#include <cmath>

#include "core/util/geometry.hpp"
#include "storage/blob_codec.hpp"
#include "storage/unix_time.hpp"

namespace artslam::storage {

namespace {
constexpr std::int64_t kKeyframe = 1, kMatched = 2, kDegraded = 4;
}

void upsert_frame_poses(SqlConnection& db, SessionId session, std::span<const FramePose> frames) {
  auto q = db.cached(
      "INSERT INTO frame_poses (session_id, seq, stamp, pose, keyframe_id, flags, fitness, degraded_reason) "
      "VALUES (?, ?, ?, ?, ?, ?, ?, ?) ON CONFLICT (session_id, seq) DO UPDATE SET stamp = excluded.stamp, "
      "pose = excluded.pose, keyframe_id = excluded.keyframe_id, flags = excluded.flags, fitness = excluded.fitness, "
      "degraded_reason = excluded.degraded_reason");
  for (const FramePose& f : frames) {
    if (!is_finite(f.pose))
      throw StoreError("the pose of scan " + std::to_string(f.seq) + " is not finite", StoreErrc::kInvalid);
    q->reset();
    q->bind(1, session).bind(2, static_cast<std::int64_t>(f.seq)).bind(3, f.stamp).bind_blob(4, pose_blob(f.pose));
    q->bind(5, static_cast<std::int64_t>(f.keyframe_id));
    q->bind(6, (f.keyframe ? kKeyframe : 0) | (f.matched ? kMatched : 0) | (f.degraded ? kDegraded : 0));
    if (std::isfinite(f.fitness)) q->bind(7, f.fitness);
    q->bind(8, f.degraded_reason);
    q->run();
  }
}

std::vector<FramePose> select_frame_poses(SqlConnection& db, SessionId session) {
  auto q = db.cached(
      "SELECT seq, stamp, pose, keyframe_id, flags, fitness, degraded_reason FROM frame_poses WHERE session_id = ? "
      "ORDER BY seq");
  q->bind(1, session);
  std::vector<FramePose> out;
  while (q->step()) {
    FramePose f;
    f.seq = static_cast<std::uint64_t>(q->column_int(0));
    f.stamp = q->column_double(1);
    f.pose = pose_from_blob(q->column_blob_view(2), "frame pose");
    f.keyframe_id = static_cast<std::uint64_t>(q->column_int(3));
    const std::int64_t flags = q->column_int(4);
    f.keyframe = flags & kKeyframe;
    f.matched = flags & kMatched;
    f.degraded = flags & kDegraded;
    if (!q->column_is_null(5)) f.fitness = q->column_double(5);
    f.degraded_reason = q->column_text(6);
    out.push_back(std::move(f));
  }
  return out;
}

void upsert_frontend_state(SqlConnection& db, SessionId session, const FrontEndState& state) {
  auto q = db.cached(
      "INSERT INTO frontend_state (session_id, last_seq, state, saved_at) VALUES (?, ?, ?, ?) "
      "ON CONFLICT (session_id) DO UPDATE SET last_seq = excluded.last_seq, state = excluded.state, "
      "saved_at = excluded.saved_at");
  q->bind(1, session);
  if (state.last_seq) q->bind(2, static_cast<std::int64_t>(*state.last_seq));
  q->bind_blob(3, state.bytes).bind(4, unix_now());
  q->run();
}

std::optional<FrontEndState> select_frontend_state(SqlConnection& db, SessionId session) {
  auto q = db.cached("SELECT last_seq, state, saved_at FROM frontend_state WHERE session_id = ?");
  q->bind(1, session);
  if (!q->step()) return std::nullopt;
  FrontEndState s;
  if (!q->column_is_null(0)) s.last_seq = static_cast<std::uint64_t>(q->column_int(0));
  s.bytes = q->column_blob(1);
  s.saved_at = q->column_double(2);
  return s;
}

}  // namespace artslam::storage
