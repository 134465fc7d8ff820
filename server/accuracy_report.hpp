#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "api/types.hpp"
#include "core/eval/evaluation.hpp"
#include "core/tracking/frame_pose.hpp"

// GET …/sessions/{s}/report (docs/api.md): a session's per-scan poses against its ground truth with
// core/eval, computed on demand from what the store holds (so also while the session is processing).

namespace artslam::server {

// `frames` are the session's poses in the map frame, in seq order (MapStore::optimized_frame_poses, what
// GET …/trajectory answers); they are made relative to the first one, as `artslam run` writes
// poses_kitti.txt, and paired with `truth` (pose i = scan seq i) by seq where both have the scan.
// api::conflict when fewer than 2 scans pair.
Evaluation evaluate_session(const Trajectory& truth, const std::vector<FramePose>& frames, const std::string& session);

// The report of an evaluation: its JSON, the plot names, and the series decimated by evenly_spaced().
api::AccuracyReport accuracy_report(const Evaluation& evaluation, std::int64_t session_id, const std::string& state);

// At most `at_most` (>= 2) indices of 0..n-1, evenly spaced, the first and the last included; all when
// n <= at_most.
std::vector<std::size_t> evenly_spaced(std::size_t n, std::size_t at_most);

}  // namespace artslam::server
