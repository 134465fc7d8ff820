#include "core/pipeline/pipeline.hpp"

#include <chrono>
#include <limits>

namespace artslam {

namespace {

ExecutionMode mode_of(const SlamConfig& config) {
  return config.run.threaded ? ExecutionMode::kThreaded : ExecutionMode::kSequential;
}

}  // namespace

Pipeline::Pipeline(const SlamConfig& config, const DriveSetup& setup, PipelineSink& sink)
    : config_(config),
      sink_(sink),
      screen_(config.graph.gps_max_jump),
      gps_closed_(!config.graph.use_gps),
      imu_closed_(!config.graph.use_imu),
      backend_(config, setup.T_lidar_imu, setup.map_origin, setup.prior_map),
      executor_(mode_of(config)),
      frontend_(config, executor_, setup.T_lidar_imu),
      backend_stage_(executor_, "backend", 1, [this](const std::shared_ptr<const BackEndItem>& item) { run_backend(*item); }) {
  frames_sub_ = frontend_.frames.subscribe([this](const FramePoseConstPtr& f) {
    std::lock_guard lock(sink_mutex_);
    sink_.on_frame(*f);
  });
  keyframes_sub_ = frontend_.keyframes.subscribe([this](const KeyframeConstPtr& kf) {
    {
      std::lock_guard lock(sink_mutex_);
      sink_.on_keyframe(kf);
    }
    on_keyframe(kf);
  });
}

Pipeline::~Pipeline() {
  try {
    executor_.drain();
  } catch (...) {
    // Errors were reported by run_until_idle() or finish(); a destructor must not throw.
  }
}

void Pipeline::add_gps(const std::vector<GpsFix>& fixes) {
  std::lock_guard lock(gate_mutex_);
  if (gps_closed_) return;
  for (const GpsFix& f : fixes) {
    if (f.stamp <= handed_until_gps_) {
      ++late_;
      continue;
    }
    for (auto& accepted : screen_.push(f)) fixes_.push_back(std::move(accepted));
  }
  release_ready(false);
}

void Pipeline::add_imu(const std::vector<ImuSample>& samples) {
  frontend_.add_imu(samples);  // its gyro, for deskewing
  std::lock_guard lock(gate_mutex_);
  if (imu_closed_) return;
  for (const ImuSample& s : samples) {
    if (s.stamp <= handed_until_imu_ || s.stamp < imu_until_) {
      ++late_;
      continue;
    }
    imu_.push_back(s);
    imu_until_ = s.stamp;
  }
  release_ready(false);
}

void Pipeline::close_gps() {
  std::lock_guard lock(gate_mutex_);
  if (!gps_closed_)
    for (auto& accepted : screen_.flush()) fixes_.push_back(std::move(accepted));
  gps_closed_ = true;
  release_ready(false);
}

void Pipeline::close_imu() {
  std::lock_guard lock(gate_mutex_);
  imu_closed_ = true;
  release_ready(false);
}

void Pipeline::push(ScanConstPtr scan) { frontend_.push(std::move(scan)); }

void Pipeline::run_until_idle() { executor_.run_until_idle(); }

void Pipeline::finish() {
  executor_.run_until_idle();  // every keyframe made
  close_gps();
  close_imu();
  {
    std::lock_guard lock(gate_mutex_);
    release_ready(true);
  }
  executor_.drain();
}

void Pipeline::on_keyframe(const KeyframeConstPtr& kf) {
  const auto begin = std::chrono::steady_clock::now();
  std::lock_guard lock(gate_mutex_);
  waiting_.push_back(kf);
  release_ready(false);
  stall_ms_ += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin).count();
}

// A keyframe goes on once both sensor streams are decided past it; it takes the fixes and samples stamped up to
// that point and no others, so what the back end sees depends on the stamps alone.
void Pipeline::release_ready(bool all) {
  const double gps_gap = config_.graph.gps_max_time_gap;
  while (!waiting_.empty() || all) {
    const KeyframeConstPtr kf = waiting_.empty() ? nullptr : waiting_.front();
    const double inf = std::numeric_limits<double>::infinity();
    const double gps_cut = kf ? kf->stamp + gps_gap : inf, imu_cut = kf ? kf->stamp + kImuMaxTimeGap : inf;
    if (kf && !all) {
      if (!gps_closed_ && screen_.decided_until() < gps_cut) return;
      if (!imu_closed_ && imu_until_ < imu_cut) return;
    }
    auto item = std::make_shared<BackEndItem>();
    item->keyframe = kf;
    while (!fixes_.empty() && fixes_.front().stamp <= gps_cut) item->fixes.push_back(fixes_.front()), fixes_.pop_front();
    while (!imu_.empty() && imu_.front().stamp <= imu_cut) item->imu.push_back(imu_.front()), imu_.pop_front();
    handed_until_gps_ = std::max(handed_until_gps_, gps_cut);
    handed_until_imu_ = std::max(handed_until_imu_, imu_cut);
    backend_stage_.push(std::move(item));
    if (!kf) return;  // the final item
    waiting_.pop_front();
  }
}

void Pipeline::run_backend(const BackEndItem& item) {
  if (!item.fixes.empty()) backend_.add_gps(item.fixes);
  if (!item.imu.empty()) backend_.add_imu(item.imu);
  if (item.keyframe) backend_.add(item.keyframe);
  else backend_.finish();
  emit_backend_results();
}

void Pipeline::emit_backend_results() {
  std::lock_guard lock(sink_mutex_);
  const auto& kfs = backend_.keyframes();
  const bool optimized = backend_.graph_ms().size() != optimizations_seen_;
  optimizations_seen_ = backend_.graph_ms().size();
  for (const auto& e : backend_.take_edges()) sink_.on_edge(e);
  for (; loops_seen_ < backend_.loops().size(); ++loops_seen_) sink_.on_loop(backend_.loops()[loops_seen_]);
  // After an alignment or an optimisation every keyframe may have moved; otherwise only the new ones are news.
  const bool newly_aligned = backend_.gps_usage().aligned && !anchored_;
  const std::size_t first = optimized || newly_aligned ? 0 : keyframes_seen_;
  if (first < kfs.size()) {
    std::vector<Eigen::Isometry3d> poses;
    poses.reserve(kfs.size() - first);
    for (std::size_t i = first; i < kfs.size(); ++i) poses.push_back(backend_.pose(kfs[i]->id));
    sink_.on_poses(kfs[first]->id, poses);
  }
  keyframes_seen_ = kfs.size();
  if (backend_.placement() && !placed_reported_) {
    placed_reported_ = true;
    sink_.on_placed(*backend_.placement());
  }
  if (newly_aligned) {
    anchored_ = true;
    sink_.on_anchored(*backend_.enu());
  }
}

void Pipeline::restore(const FrontEnd::State& state, const Scan* previous_raw, const std::vector<KeyframeConstPtr>& keyframes) {
  for (const auto& kf : keyframes) on_keyframe(kf);
  executor_.run_until_idle();
  frontend_.restore(state, previous_raw);
}

std::vector<StageStats> Pipeline::stats() const {
  std::vector<StageStats> out = executor_.stats();
  if (auto ms = frontend_.deskew_ms(); !ms.empty()) out.push_back(StageStats{"deskew", ms.size(), 0, 0, std::move(ms)});
  out.push_back(StageStats{"loop", backend_.loop_ms().size(), 0, 0, backend_.loop_ms()});
  out.push_back(StageStats{"graph", backend_.graph_ms().size(), 0, 0, backend_.graph_ms()});
  return out;
}

double Pipeline::frontend_stall_ms() const {
  std::lock_guard lock(gate_mutex_);
  return stall_ms_;
}

}  // namespace artslam
