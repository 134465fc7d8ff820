#pragma once
#include <chrono>

namespace artslam::storage {

// Wall-clock time as Unix seconds: the store's created/received/updated stamps.
inline double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace artslam::storage
