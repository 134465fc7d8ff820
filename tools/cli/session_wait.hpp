#pragma once
#include <string>

#include "api/client.hpp"

namespace artslam::cli {

// Polls the session until it is done or failed, showing its progress on a terminal; returns its status.
api::SessionStatus wait_for_session(api::ApiClient& client, const std::string& map, const std::string& session,
                                    double poll_s = 1.0);

// One session as a few lines of text (or its JSON) on stdout.
void print_session(const api::SessionStatus& s, bool json);

}  // namespace artslam::cli
