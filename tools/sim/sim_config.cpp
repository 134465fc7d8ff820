#include "tools/sim/sim_config.hpp"

#include <stdexcept>

namespace artslam::sim {

Scenario parse_scenario(const std::string& name) {
  if (name == "loop") return Scenario::kLoop;
  if (name == "noloop") return Scenario::kNoLoop;
  if (name == "hills") return Scenario::kHills;
  if (name == "sparse") return Scenario::kSparse;
  throw std::invalid_argument("unknown scenario '" + name + "' (choose loop, noloop, hills or sparse)");
}

LidarModel parse_lidar_model(const std::string& name) {
  if (name == "hdl64") return LidarModel::kHdl64;
  if (name == "vlp16") return LidarModel::kVlp16;
  if (name == "os128") return LidarModel::kOs128;
  throw std::invalid_argument("unknown LiDAR model '" + name + "' (choose hdl64, vlp16 or os128)");
}

SweepStamp parse_sweep_stamp(const std::string& name) {
  if (name == "start") return SweepStamp::kStart;
  if (name == "middle") return SweepStamp::kMiddle;
  if (name == "end") return SweepStamp::kEnd;
  throw std::invalid_argument("unknown sweep stamp '" + name + "' (choose start, middle or end)");
}

std::string to_string(SweepStamp s) {
  switch (s) {
    case SweepStamp::kStart: return "start";
    case SweepStamp::kMiddle: return "middle";
    case SweepStamp::kEnd: return "end";
  }
  return "?";
}

double stamp_fraction(SweepStamp s) {
  switch (s) {
    case SweepStamp::kStart: return 0.0;
    case SweepStamp::kMiddle: return 0.5;
    case SweepStamp::kEnd: return 1.0;
  }
  return 0.5;
}

std::string to_string(Scenario s) {
  switch (s) {
    case Scenario::kLoop: return "loop";
    case Scenario::kNoLoop: return "noloop";
    case Scenario::kHills: return "hills";
    case Scenario::kSparse: return "sparse";
  }
  return "?";
}

std::string to_string(LidarModel m) {
  switch (m) {
    case LidarModel::kHdl64: return "hdl64";
    case LidarModel::kVlp16: return "vlp16";
    case LidarModel::kOs128: return "os128";
  }
  return "?";
}

}  // namespace artslam::sim
