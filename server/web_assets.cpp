#include "server/web_assets.hpp"

#include <cctype>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <unistd.h>

#include "api/route_table.hpp"

namespace artslam::server {

namespace {

std::string media_type(const std::filesystem::path& name) {
  static const std::map<std::string, std::string> types = {
      {".html", "text/html; charset=utf-8"}, {".js", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},   {".json", "application/json"},
      {".svg", "image/svg+xml"},             {".png", "image/png"},
      {".ico", "image/x-icon"},              {".txt", "text/plain; charset=utf-8"}};
  const auto it = types.find(name.extension().string());
  return it == types.end() ? "application/octet-stream" : it->second;
}

bool plain_name(const std::string& name) {
  if (name.empty() || name.front() == '.') return false;
  for (const char c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-')) return false;
  return true;
}

bool has_index(const std::filesystem::path& folder) {
  std::error_code ec;
  return std::filesystem::is_regular_file(folder / "index.html", ec);
}

std::filesystem::path executable_folder() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path() : exe.parent_path();
}

}  // namespace

std::optional<std::filesystem::path> find_web_folder(const std::string& configured) {
  if (!configured.empty()) {
    if (!has_index(configured))
      throw std::runtime_error("http.web_root '" + configured + "' holds no index.html (build the viewer: cmake --build)");
    return std::filesystem::path(configured);
  }
  if (const auto bin = executable_folder(); !bin.empty() && has_index(bin / ARTSLAM_WEB_FROM_BIN))
    return (bin / ARTSLAM_WEB_FROM_BIN).lexically_normal();
  if (has_index(ARTSLAM_BUILD_WEB_DIR)) return std::filesystem::path(ARTSLAM_BUILD_WEB_DIR);
  return std::nullopt;
}

std::shared_ptr<const WebAssets> load_web_assets(const std::filesystem::path& folder) {
  if (!has_index(folder)) throw std::runtime_error(folder.string() + ": no index.html (the viewer is not built there)");
  auto assets = std::make_shared<WebAssets>();
  assets->folder = folder;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_regular_file() || !plain_name(name)) continue;
    std::ifstream in(entry.path(), std::ios::binary);
    std::ostringstream body;
    if (!in || !(body << in.rdbuf())) throw std::runtime_error(entry.path().string() + ": cannot read");
    assets->files[name] = {body.str(), media_type(entry.path())};
  }
  return assets;
}

void bind_web_assets(api::RouteTable& table, std::shared_ptr<const WebAssets> assets) {
  auto serve = [assets](const std::string& name, httplib::Response& res) {
    const auto it = assets->files.find(name);
    if (it == assets->files.end()) {
      res.status = 404;  // the route table writes the JSON body
      return;
    }
    res.status = 200;
    // The page only talks to this server; the viewer's inline styles are the one exception.
    res.set_header("Content-Security-Policy",
                   "default-src 'self'; img-src 'self' blob: data:; style-src 'self' 'unsafe-inline'; "
                   "connect-src 'self'; frame-ancestors 'none'");
    res.set_header("X-Content-Type-Options", "nosniff");
    res.set_header("Referrer-Policy", "no-referrer");
    res.set_header("Cache-Control", "no-cache");
    res.set_content(it->second.body, it->second.content_type);
  };
  table.add_page("/", [serve](const httplib::Request&, httplib::Response& res) { serve("index.html", res); });
  table.add_page(R"(/([A-Za-z0-9_][A-Za-z0-9._-]*))",
                 [serve](const httplib::Request& req, httplib::Response& res) { serve(req.matches[1], res); });
}

}  // namespace artslam::server
