#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "core/eval/evaluation.hpp"
#include "core/eval/report.hpp"
#include "core/io/io_error.hpp"
#include "core/io/trajectory_format.hpp"
#include "eval_helpers.hpp"
#include "temp_dir.hpp"

using namespace artslam;
using artslam::test::TempDir;
using artslam::test::wiggly_path;
using artslam::test::write_text;
using ::testing::Contains;
using ::testing::HasSubstr;

namespace {

std::string read_all(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A small well-formedness check (no XML library here): tags nest and close, attributes are quoted,
// text holds no bare '<' or '&'. Returns "" when fine, else what is wrong.
std::string xml_problem(const std::string& doc) {
  std::vector<std::string> open;
  std::size_t i = 0;
  while (i < doc.size()) {
    if (doc[i] == '&') {
      const auto semi = doc.find(';', i);
      const auto entity = doc.substr(i, semi == std::string::npos ? 0 : semi - i + 1);
      if (entity != "&amp;" && entity != "&lt;" && entity != "&gt;" && entity != "&quot;")
        return "bare & at " + std::to_string(i);
      i = semi + 1;
      continue;
    }
    if (doc[i] != '<') {
      ++i;
      continue;
    }
    const auto end = doc.find('>', i);
    if (end == std::string::npos) return "unclosed tag at " + std::to_string(i);
    std::string tag = doc.substr(i + 1, end - i - 1);
    i = end + 1;
    if (tag.find('<') != std::string::npos) return "'<' inside a tag: " + tag;
    if (std::count(tag.begin(), tag.end(), '"') % 2) return "unbalanced quotes: " + tag;
    if (tag.starts_with("?") || tag.starts_with("!")) continue;
    if (tag.starts_with("/")) {
      if (open.empty() || open.back() != tag.substr(1)) return "mismatched </" + tag.substr(1) + ">";
      open.pop_back();
      if (open.empty() && doc.find('<', i) != std::string::npos) return "content after the root element";
      continue;
    }
    const bool self_closing = tag.ends_with("/");
    const std::string name = tag.substr(0, tag.find_first_of(" \t\n/"));
    if (name.empty()) return "empty tag name";
    if (open.empty() && name != "svg") return "root is <" + name + ">, not <svg>";
    if (!self_closing) open.push_back(name);
  }
  return open.empty() ? "" : "<" + open.back() + "> never closed";
}

Evaluation sample_evaluation() {
  const auto gt = wiggly_path(400);
  Trajectory est = gt;
  for (std::size_t i = 0; i < est.size(); ++i)
    est.poses[i].translation() *= 1.0 + 1e-4 * static_cast<double>(i);
  EvalOptions o;
  o.gt_name = "gt <00>.txt";  // characters that must be escaped in SVG text
  o.est_name = "est&run.txt";
  return evaluate(gt, est, o);
}

}  // namespace

TEST(Eval, XmlCheckerCatchesBrokenDocuments) {
  EXPECT_EQ(xml_problem("<svg a=\"1\"><g><line/></g></svg>"), "");
  EXPECT_NE(xml_problem("<svg><g></svg>"), "");
  EXPECT_NE(xml_problem("<svg><text>a & b</text></svg>"), "");
  EXPECT_NE(xml_problem("<svg><g>"), "");
}

TEST(Eval, JsonHoldsTheRequiredKeys) {
  const auto ev = sample_evaluation();
  const auto j = nlohmann::json::parse(evaluation_json(ev));
  for (const char* key : {"rmse", "mean", "median", "std", "max"})
    EXPECT_TRUE(j["ate"][key].is_number()) << key;
  for (const char* key : {"t_err_pct", "r_err_deg_per_100m", "segments"})
    EXPECT_TRUE(j["kitti"][key].is_number()) << key;
  EXPECT_TRUE(j["kitti"]["lengths_m"].is_array());
  for (const char* key : {"trans_rmse_m", "rot_rmse_deg"}) EXPECT_TRUE(j["rpe"][key].is_number()) << key;
  EXPECT_EQ(j["frames"], 400);
  EXPECT_EQ(j["align"], "se3");
  EXPECT_DOUBLE_EQ(j["ate"]["rmse"].get<double>(), ev.ate.stats.rmse);
  EXPECT_DOUBLE_EQ(j["kitti"]["t_err_pct"].get<double>(), ev.kitti.t_err_pct);
  EXPECT_EQ(j["kitti"]["segments"], ev.kitti.segments.size());
  EXPECT_DOUBLE_EQ(j["path_length_m"].get<double>(), ev.path_length_m());
  EXPECT_EQ(j["association"], "index");
}

TEST(Eval, JsonWritesNullWhenNoKittiSegmentFits) {
  const auto j = nlohmann::json::parse(evaluation_json(evaluate(wiggly_path(5), wiggly_path(5))));
  EXPECT_TRUE(j["kitti"]["t_err_pct"].is_null());
  EXPECT_EQ(j["kitti"]["segments"], 0);
  EXPECT_TRUE(j["kitti"]["short_segments"].get<bool>());
}

TEST(Eval, PlotsAreWellFormedSvg) {
  TempDir dir;
  const auto files = write_eval_plots(sample_evaluation(), dir / "plots");
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(files[0].filename(), "trajectory.svg");
  EXPECT_EQ(files[1].filename(), "error_over_distance.svg");
  for (const auto& f : files) {
    const auto text = read_all(f);
    EXPECT_TRUE(text.starts_with("<svg")) << f;
    EXPECT_TRUE(text.ends_with("</svg>\n")) << f;
    EXPECT_EQ(xml_problem(text), "") << f;
    EXPECT_LT(text.size(), 200'000u) << f;
    EXPECT_THAT(text, HasSubstr("est&amp;run.txt vs gt &lt;00&gt;.txt"));
  }
  EXPECT_THAT(read_all(files[0]), HasSubstr("ATE [m]"));    // the colour bar
  EXPECT_THAT(read_all(files[0]), HasSubstr(" m</text>"));  // the scale bar
  EXPECT_THAT(read_all(files[1]), HasSubstr("distance travelled along the truth [m]"));
}

// The plots by name (what the server answers) are the files' documents; no other name is a plot.
TEST(Eval, PlotsByNameAreTheFilesDocuments) {
  TempDir dir;
  const auto ev = sample_evaluation();
  const auto files = write_eval_plots(ev, dir.path());
  ASSERT_EQ(files.size(), eval_plot_names().size());
  for (std::size_t i = 0; i < files.size(); ++i) {
    EXPECT_EQ(files[i].filename().string(), eval_plot_names()[i]);
    EXPECT_EQ(read_all(files[i]), eval_plot_svg(ev, eval_plot_names()[i]));
  }
  EXPECT_THROW(eval_plot_svg(ev, "../trajectory.svg"), std::invalid_argument);
}

TEST(Eval, PlotsOfIdenticalTrajectoriesAreStillValid) {
  TempDir dir;
  const auto ev = evaluate(wiggly_path(3), wiggly_path(3));
  for (const auto& f : write_eval_plots(ev, dir.path())) EXPECT_EQ(xml_problem(read_all(f)), "") << f;
}

TEST(Eval, MismatchedCountsAreAnErrorNamingBothFiles) {
  EvalOptions o;
  o.gt_name = "00.txt";
  o.est_name = "run.txt";
  try {
    evaluate(wiggly_path(10), wiggly_path(9), o);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("run.txt has 9 poses but 00.txt has 10"));
    EXPECT_THAT(e.what(), HasSubstr("only the first 9"));
  }
  EXPECT_THROW(evaluate(wiggly_path(1), wiggly_path(1), o), std::runtime_error);
}

TEST(Eval, ByTimeNeedsTwoAssociatedPosesAndWarnsAboutTheRest) {
  auto gt = wiggly_path(20), est = wiggly_path(20);
  for (int i = 0; i < 20; ++i) {
    gt.stamps.push_back(0.1 * i);
    est.stamps.push_back(100 + 0.1 * i);  // another clock
  }
  EvalOptions o;
  o.gt_name = "gt.tum";
  o.est_name = "est.tum";
  try {
    evaluate(gt, est, o);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("only 0 of 20 poses of est.tum"));
    EXPECT_THAT(e.what(), HasSubstr("gt.tum"));
  }
  for (int i = 0; i < 20; ++i) est.stamps[static_cast<std::size_t>(i)] = i < 15 ? 0.1 * i + 0.005 : 50.0 + i;
  const auto ev = evaluate(gt, est, o);
  EXPECT_TRUE(ev.by_time);
  EXPECT_EQ(ev.frames(), 15u);
  EXPECT_THAT(ev.warnings,
              Contains(HasSubstr("associated 15 of 20 estimated poses (truth has 20) within 0.02 s")));
  EXPECT_NEAR(ev.ate.stats.rmse, 0, 1e-9);
}

TEST(Eval, OneSideWithoutStampsAssociatesByIndex) {
  auto gt = wiggly_path(30);
  for (int i = 0; i < 30; ++i) gt.stamps.push_back(5.0 + 0.1 * i);
  const auto ev = evaluate(gt, wiggly_path(30));
  EXPECT_FALSE(ev.by_time);
  EXPECT_EQ(ev.frames(), 30u);
}

TEST(Eval, ReadTrajectoryGuessesTheFormatAndNamesBadFiles) {
  TempDir dir;
  write_text(dir / "k.txt", "1 0 0 1 0 1 0 2 0 0 1 3\n1 0 0 4 0 1 0 5 0 0 1 6\n");
  write_text(dir / "t.tum", "# t x y z qx qy qz qw\n0.5 1 2 3 0 0 0 1\n");
  write_text(dir / "empty.txt", "\n# nothing\n");
  write_text(dir / "blank.txt", "\n  \n");
  write_text(dir / "odd.txt", "1 2 3\n");
  EXPECT_EQ(detect_trajectory_format(dir / "k.txt"), TrajectoryFormat::kitti);
  EXPECT_EQ(detect_trajectory_format(dir / "t.tum"), TrajectoryFormat::tum);
  EXPECT_EQ(read_trajectory(dir / "k.txt", std::nullopt).size(), 2u);
  EXPECT_EQ(read_trajectory(dir / "t.tum", std::nullopt).stamps, std::vector<double>{0.5});
  auto error_of = [](const std::filesystem::path& f, std::optional<TrajectoryFormat> format) {
    try {
      read_trajectory(f, format);
    } catch (const IoError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(error_of(dir / "missing.txt", std::nullopt), HasSubstr("missing.txt"));
  EXPECT_THAT(error_of(dir / "empty.txt", std::nullopt), HasSubstr("empty.txt: holds no poses"));
  EXPECT_THAT(error_of(dir / "blank.txt", TrajectoryFormat::kitti), HasSubstr("blank.txt: holds no poses"));
  EXPECT_THAT(error_of(dir / "odd.txt", std::nullopt), HasSubstr("odd.txt:1: neither KITTI"));
  EXPECT_THAT(error_of(dir / "t.tum", TrajectoryFormat::kitti), HasSubstr("t.tum:1"));
}
