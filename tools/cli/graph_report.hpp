#pragma once
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "core/graph/pose_graph.hpp"

namespace artslam::cli {

// report.json's "graph": χ² per edge kind after the final optimisation (per_dof near 1: the weights match the
// errors). Written by `artslam run` and `artslam run --store` alike.
inline nlohmann::json graph_report(const std::map<EdgeKind, Chi2>& chi2) {
  nlohmann::json kinds = nlohmann::json::object();
  for (const auto& [kind, c] : chi2)
    kinds[std::string(to_string(kind))] = {{"edges", c.edges}, {"chi2", c.chi2}, {"dof", c.dof}, {"per_dof", c.per_dof()}};
  return {{"chi2", kinds}};
}

}  // namespace artslam::cli
