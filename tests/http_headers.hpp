#pragma once
#include <string>

// After Eigen (include this where httplib may be included): httplib's <resolv.h> defines a `_res` macro
// that breaks Eigen.
#include <httplib.h>

namespace artslam::test {

// The Authorization header of a bearer token, as every /v1 call carries it.
inline httplib::Headers bearer(const std::string& token) { return {{"Authorization", "Bearer " + token}}; }

}  // namespace artslam::test
