#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "api/client.hpp"
#include "api/validation.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/server_options.hpp"

// artslam download --server URL --map M [--session S] --what trajectory|map --format F [--crs C]
// [--bbox …|--bbox-wgs84 …] -o FILE: a session's (or the whole map's) trajectory or map from the server, the
// same files artslam run writes; a georeferenced PCD's sidecar is written beside it as FILE.json.

namespace artslam::cli {

namespace {

namespace fs = std::filesystem;

struct DownloadOptions {
  ServerOptions server;
  std::string map, session, what = "map", format, crs = "enu", bbox, bbox_wgs84, output;
  std::optional<double> voxel;
};

void write_atomically(const fs::path& file, const std::string& bytes) {
  if (file.has_parent_path()) fs::create_directories(file.parent_path());
  const fs::path partial = file.string() + ".partial";
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) throw std::runtime_error(partial.string() + ": cannot write");
  }
  fs::rename(partial, file);
}

std::string request_path(const DownloadOptions& o) {
  std::string path = "/v1/maps/" + o.map + (o.session.empty() ? "" : "/sessions/" + o.session);
  if (o.what == "trajectory") {
    const std::string format = o.format.empty() ? "kitti" : o.format;
    api::parse_trajectory_format(format);  // a wrong one is refused before anything is asked
    return path + "/trajectory?format=" + format;
  }
  if (o.what != "map") throw std::runtime_error("--what must be trajectory or map, not '" + o.what + "'");
  const std::string format = o.format.empty() ? "pcd" : o.format;
  if (format != "pcd" && format != "ply" && format != "las" && format != "bt")
    throw std::runtime_error("a map downloads as pcd, ply, las or bt, not '" + format + "'");
  path += "/export?format=" + format + "&crs=" + o.crs;
  if (!o.bbox.empty()) path += "&bbox=" + o.bbox;
  if (!o.bbox_wgs84.empty()) path += "&bbox_wgs84=" + o.bbox_wgs84;
  if (o.voxel) path += "&voxel=" + std::to_string(*o.voxel);
  return path;
}

void run_download(const DownloadOptions& o) {
  if (!o.bbox.empty()) api::parse_enu_box(o.bbox, "--bbox");
  if (!o.bbox_wgs84.empty()) api::parse_wgs84_box(o.bbox_wgs84, "--bbox-wgs84");
  api::ApiClient client(client_options(o.server));
  const auto d = client.download(request_path(o));
  write_atomically(o.output, d.body);
  std::cout << "wrote " << o.output << " (" << d.body.size() << " bytes)\n";
  if (const auto it = d.headers.find("X-Artslam-Georef"); it != d.headers.end()) {
    // The server's sidecar, naming the file as it is called here.
    auto sidecar = nlohmann::json::parse(it->second, nullptr, false);
    if (sidecar.is_discarded()) throw std::runtime_error("the server sent a malformed georeference sidecar");
    sidecar["cloud"] = fs::path(o.output).filename().string();
    write_atomically(o.output + ".json", sidecar.dump(2) + "\n");
    std::cout << "wrote " << o.output << ".json (its georeference: absolute = stored + offset)\n";
  }
}

}  // namespace

void add_download_command(CLI::App& app) {
  auto o = std::make_shared<DownloadOptions>();
  auto* cmd = app.add_subcommand("download", "A trajectory or map from artslam-server as a file");
  add_server_options(*cmd, o->server);
  cmd->add_option("--map", o->map, "Map name or id")->required();
  cmd->add_option("--session", o->session, "One session (name or id); default: every session of the map");
  cmd->add_option("--what", o->what, "trajectory | map")->capture_default_str();
  cmd->add_option("--format", o->format, "kitti | tum | geojson (trajectory); pcd | ply | bt (map)");
  cmd->add_option("--crs", o->crs, "enu | utm | ecef (map; bt is always enu)")->capture_default_str();
  cmd->add_option("--bbox", o->bbox, "xmin,ymin,xmax,ymax[ or with z] in the map's ENU frame, metres");
  cmd->add_option("--bbox-wgs84", o->bbox_wgs84, "west,south,east,north, degrees");
  cmd->add_option("--voxel", o->voxel, "Map: merging voxel, metres (0 = every point; default: the server's)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("-o,--output", o->output, "Output file")->required();
  cmd->callback([o] { run_download(*o); });
}

}  // namespace artslam::cli
