#include "storage/frontend_state_codec.hpp"

#include "storage/byte_io.hpp"

namespace artslam::storage {

namespace {

constexpr std::uint32_t kVersion = 1;
constexpr std::int64_t kNone = -1;

void put_pose(ByteWriter& w, const Eigen::Isometry3d& pose) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) w.put<double>(pose.matrix()(r, c));
}

Eigen::Isometry3d get_pose(ByteReader& r) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  for (int row = 0; row < 3; ++row)
    for (int c = 0; c < 4; ++c) pose.matrix()(row, c) = r.get<double>();
  return pose;
}

void put_optional(ByteWriter& w, const std::optional<std::uint64_t>& v) {
  w.put<std::int64_t>(v ? static_cast<std::int64_t>(*v) : kNone);
}

std::optional<std::uint64_t> get_optional(ByteReader& r) {
  const auto v = r.get<std::int64_t>();
  if (v < kNone) r.fail("a negative id");
  return v == kNone ? std::nullopt : std::optional<std::uint64_t>(static_cast<std::uint64_t>(v));
}

}  // namespace

std::vector<std::uint8_t> encode_frontend_state(const FrontEnd::State& s) {
  ByteWriter w;
  w.put<std::uint32_t>(kVersion);
  w.put<std::uint8_t>(s.tracker.started ? 1 : 0);
  put_pose(w, s.tracker.last_pose);
  put_pose(w, s.tracker.last_motion);
  w.put<double>(s.tracker.accum_distance);
  w.put<std::uint64_t>(s.tracker.next_keyframe_id);
  put_optional(w, s.tracker.keyframe ? std::optional<std::uint64_t>(s.tracker.keyframe->id) : std::nullopt);
  put_pose(w, s.pretracker.last_motion);
  w.put<std::uint8_t>(s.pretracker.have_history ? 1 : 0);
  put_optional(w, s.next_seq);
  return w.take();
}

DecodedFrontEndState decode_frontend_state(std::span<const std::uint8_t> bytes) {
  ByteReader r(bytes, "front-end state");
  if (const auto version = r.get<std::uint32_t>(); version != kVersion)
    r.fail("version " + std::to_string(version) + ", this build reads " + std::to_string(kVersion));
  DecodedFrontEndState d;
  d.state.tracker.started = r.get<std::uint8_t>() != 0;
  d.state.tracker.last_pose = get_pose(r);
  d.state.tracker.last_motion = get_pose(r);
  d.state.tracker.accum_distance = r.get<double>();
  d.state.tracker.next_keyframe_id = r.get<std::uint64_t>();
  d.keyframe_id = get_optional(r);
  d.state.pretracker.last_motion = get_pose(r);
  d.state.pretracker.have_history = r.get<std::uint8_t>() != 0;
  d.state.next_seq = get_optional(r);
  if (r.remaining() != 0) r.fail(std::to_string(r.remaining()) + " bytes left over");
  return d;
}

}  // namespace artslam::storage
