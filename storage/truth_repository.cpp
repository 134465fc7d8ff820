#include "storage/truth_repository.hpp"

#include "core/util/geometry.hpp"
#include "storage/blob_codec.hpp"

namespace artslam::storage {

void replace_ground_truth(SqlConnection& db, SessionId session, const Trajectory& truth) {
  {
    auto q = db.cached("DELETE FROM ground_truth WHERE session_id = ?");
    q->bind(1, session);
    q->run();
  }
  auto q = db.cached("INSERT INTO ground_truth (session_id, seq, pose) VALUES (?, ?, ?)");
  for (std::size_t i = 0; i < truth.poses.size(); ++i) {
    if (!is_finite(truth.poses[i]))
      throw StoreError("the ground truth of scan " + std::to_string(i) + " is not finite", StoreErrc::kInvalid);
    q->reset();
    q->bind(1, session).bind(2, static_cast<std::int64_t>(i)).bind_blob(3, pose_blob(truth.poses[i]));
    q->run();
  }
}

Trajectory select_ground_truth(SqlConnection& db, SessionId session) {
  auto q = db.cached("SELECT pose FROM ground_truth WHERE session_id = ? ORDER BY seq");
  q->bind(1, session);
  Trajectory truth;
  while (q->step()) truth.poses.push_back(pose_from_blob(q->column_blob_view(0), "ground truth pose"));
  return truth;
}

}  // namespace artslam::storage
