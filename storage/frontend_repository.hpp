#pragma once
#include <optional>
#include <span>
#include <vector>

#include "core/tracking/frame_pose.hpp"
#include "storage/records.hpp"
#include "storage/sql.hpp"

// What the front end has done for a session: the pose of every scan it processed, and its saved state.

namespace artslam::storage {

void upsert_frame_poses(SqlConnection& db, SessionId session, std::span<const FramePose> frames);
std::vector<FramePose> select_frame_poses(SqlConnection& db, SessionId session);

void upsert_frontend_state(SqlConnection& db, SessionId session, const FrontEndState& state);
std::optional<FrontEndState> select_frontend_state(SqlConnection& db, SessionId session);

}  // namespace artslam::storage
