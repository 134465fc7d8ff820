#pragma once
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "core/pipeline/frontend.hpp"

namespace artslam::storage {

// FrontEnd::State as bytes for the store's front-end state row. The tracker's keyframe is saved by id (its
// cloud is in the keyframes table); decoding gives the id back for the caller to look up.
std::vector<std::uint8_t> encode_frontend_state(const FrontEnd::State& state);

struct DecodedFrontEndState {
  FrontEnd::State state;                    // tracker.keyframe left null
  std::optional<std::uint64_t> keyframe_id;  // the tracker's current keyframe
};
// StoreError(kBadFile) on damaged bytes or an unknown version.
DecodedFrontEndState decode_frontend_state(std::span<const std::uint8_t> bytes);

}  // namespace artslam::storage
