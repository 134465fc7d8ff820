#pragma once
#include "core/io/trajectory_io.hpp"
#include "storage/records.hpp"
#include "storage/sql.hpp"

// A session's ground truth: pose i is the truth of scan seq i. Functions on one connection; the caller
// holds the lease and the transaction.

namespace artslam::storage {

// Replaces the session's truth with `truth` (StoreError kInvalid naming the seq of a non-finite pose).
void replace_ground_truth(SqlConnection& db, SessionId session, const Trajectory& truth);
Trajectory select_ground_truth(SqlConnection& db, SessionId session);  // poses in seq order, no stamps

}  // namespace artslam::storage
