#pragma once
#include <string>
#include <vector>

#include "core/eval/association.hpp"
#include "core/eval/ate.hpp"
#include "core/eval/kitti_metric.hpp"
#include "core/eval/rpe.hpp"
#include "core/io/trajectory_io.hpp"

namespace artslam {

struct EvalOptions {
  Alignment align = Alignment::se3;
  double max_dt = 0.02;  // s: the largest stamp difference of an associated pair (TUM on both sides)
  // Names for messages and reports (the file names, in the CLI).
  std::string gt_name = "ground truth";
  std::string est_name = "estimate";
};

// Everything `artslam eval` reports: ATE after alignment, KITTI relative error, frame-to-frame RPE.
struct Evaluation {
  std::string gt_name, est_name;
  std::size_t gt_poses = 0, est_poses = 0;
  bool by_time = false;  // association by timestamp (both have stamps) rather than by index
  double max_dt = 0;
  Association association;
  Alignment align = Alignment::se3;
  Trajectory gt, est;              // the associated poses, pair i at index i; est as given
  Trajectory est_aligned;          // est moved by the ATE alignment (what the plots show)
  std::vector<double> distance_m;  // along gt, per associated pose
  AteResult ate;
  KittiResult kitti;  // on the unaligned estimate, as the devkit
  KittiResult kitti_short;  // the same on 10..80 m segments: local drift
  RpeResult rpe;      // on the aligned estimate (differs from unaligned only by sim3's scale)
  std::vector<std::string> warnings;

  std::size_t frames() const { return association.size(); }
  double path_length_m() const { return distance_m.empty() ? 0.0 : distance_m.back(); }
};

// Associates (by time if both trajectories have stamps, else by index), aligns and measures.
// Throws std::runtime_error naming both inputs when the counts differ under index association or
// fewer than 2 poses associate.
Evaluation evaluate(const Trajectory& gt, const Trajectory& est, const EvalOptions& options = {});

}  // namespace artslam
