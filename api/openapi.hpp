#pragma once
#include <string>

namespace artslam::api {

// The API as an OpenAPI 3.0 document (served at /openapi.json; docs/api.md is the prose). A test checks
// that every bound route is described.
const std::string& openapi_document();

}  // namespace artslam::api
