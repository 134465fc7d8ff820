#pragma once
#include <filesystem>
#include <map>
#include <optional>
#include <memory>
#include <string>

namespace artslam::api {
class RouteTable;
}

namespace artslam::server {

// The web viewer's built files (server/web/, built into <build>/web and installed in share/artslam/web),
// read into memory once at start: requests are answered from this table by exact name, so no path is
// ever built from a request.
struct WebAsset {
  std::string body, content_type;
};
struct WebAssets {
  std::filesystem::path folder;
  std::map<std::string, WebAsset> files;  // "index.html" -> its bytes and media type
};

// Where the viewer is: `configured` if not empty (an error if it holds no index.html), else the
// installed copy beside the executable (../share/artslam/web), else the build tree's. nullopt: none found.
std::optional<std::filesystem::path> find_web_folder(const std::string& configured);

// Reads every regular file directly in `folder` (names of [A-Za-z0-9._-] only). Throws
// std::runtime_error naming the folder if it has no index.html or a file cannot be read.
std::shared_ptr<const WebAssets> load_web_assets(const std::filesystem::path& folder);

// GET / (index.html) and GET /<name> for each file; bind after the API so /healthz and friends win.
void bind_web_assets(api::RouteTable& table, std::shared_ptr<const WebAssets> assets);

}  // namespace artslam::server
