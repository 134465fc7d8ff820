#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "app_harness.hpp"
#include "core/temp_dir.hpp"
#include "server/web_assets.hpp"
// After Eigen: httplib's <resolv.h> defines a `_res` macro that breaks Eigen.
#include <httplib.h>

// The viewer's files as artslam-server serves them (issue 8): from memory, by exact name, with the API
// and its open endpoints unchanged; nothing outside the viewer's folder can be reached.

using namespace artslam;
using artslam::test::AppHarness;
using artslam::test::FakeRunnerControl;
using artslam::test::TempDir;
using artslam::test::write_text;
using ::testing::HasSubstr;

namespace {

class ServerWeb : public ::testing::Test {
 protected:
  ServerWeb() : web(make_web()), config(make_config()), harness(config, control) {}
  std::filesystem::path make_web() {
    const auto w = dir / "web";
    std::filesystem::create_directories(w / "sub");
    write_text(w / "index.html", "<!doctype html><title>viewer</title>");
    write_text(w / "viewer.js", "console.log('viewer');");
    write_text(w / "viewer.css", "body{}");
    write_text(w / "sub" / "hidden.txt", "not served");
    write_text(dir / "secret.txt", "outside the web folder");
    return w;
  }
  server::ServerConfig make_config() {
    auto c = test::test_config(dir / "store.db");
    c.http.web_root = web.string();
    return c;
  }
  httplib::Result get(const std::string& path) {
    httplib::Client c("127.0.0.1", harness.port());
    return c.Get(path);
  }
  TempDir dir;
  std::filesystem::path web;
  FakeRunnerControl control;
  server::ServerConfig config;
  AppHarness harness;
};

}  // namespace

TEST_F(ServerWeb, ServesTheViewerAtTheRootWithoutAToken) {
  const auto root = get("/");
  ASSERT_TRUE(root);
  EXPECT_EQ(root->status, 200);
  EXPECT_EQ(root->body, "<!doctype html><title>viewer</title>");
  EXPECT_THAT(root->get_header_value("Content-Type"), HasSubstr("text/html"));
  EXPECT_THAT(root->get_header_value("Content-Security-Policy"), HasSubstr("default-src 'self'"));
  EXPECT_EQ(root->get_header_value("X-Content-Type-Options"), "nosniff");
  const auto js = get("/viewer.js");
  ASSERT_TRUE(js);
  EXPECT_EQ(js->status, 200);
  EXPECT_THAT(js->get_header_value("Content-Type"), HasSubstr("text/javascript"));
  EXPECT_EQ(get("/index.html")->body, root->body);
}

TEST_F(ServerWeb, TheApiAndItsOpenEndpointsStillAnswer) {
  EXPECT_EQ(nlohmann::json::parse(get("/healthz")->body)["status"], "ok");
  EXPECT_TRUE(nlohmann::json::parse(get("/openapi.json")->body).contains("paths"));
  const auto maps = get("/v1/maps");  // no token: still refused
  ASSERT_TRUE(maps);
  EXPECT_EQ(maps->status, 401);
}

TEST_F(ServerWeb, NothingOutsideTheFolderOrItsTopLevelIsServed) {
  for (const std::string path : {"/secret.txt", "/../secret.txt", "/%2e%2e/secret.txt", "/sub/hidden.txt",
                                 "/sub", "/.hidden", "/missing.js", "/web/index.html"}) {
    const auto r = get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_TRUE(r->status == 404 || r->status == 400) << path << " answered " << r->status;
    EXPECT_THAT(r->body, ::testing::Not(HasSubstr("outside the web folder"))) << path;
    EXPECT_THAT(r->body, ::testing::Not(HasSubstr("not served"))) << path;
  }
  const auto missing = nlohmann::json::parse(get("/missing.js")->body);
  EXPECT_EQ(missing["error"], "not_found");
}

TEST_F(ServerWeb, FilesAreReadOnceAtStart) {
  write_text(web / "viewer.js", "changed on disk");
  EXPECT_EQ(get("/viewer.js")->body, "console.log('viewer');");
}

TEST(WebAssets, AFolderWithoutIndexIsRefusedNamingIt) {
  TempDir dir;
  try {
    (void)server::find_web_folder(dir.path().string());
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("http.web_root"));
    EXPECT_THAT(e.what(), HasSubstr(dir.path().string()));
    EXPECT_THAT(e.what(), HasSubstr("index.html"));
  }
  EXPECT_THROW((void)server::load_web_assets(dir.path()), std::runtime_error);
}

TEST(WebAssets, OnlyPlainTopLevelNamesAreLoadedWithTheirMediaTypes) {
  TempDir dir;
  write_text(dir / "index.html", "x");
  write_text(dir / "plot.svg", "<svg/>");
  write_text(dir / "odd name.js", "no");
  const auto assets = server::load_web_assets(dir.path());
  EXPECT_EQ(assets->files.size(), 2u);
  EXPECT_EQ(assets->files.at("plot.svg").content_type, "image/svg+xml");
  EXPECT_FALSE(assets->files.count("odd name.js"));
}
