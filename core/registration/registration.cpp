#include "core/registration/registration.hpp"

#include "core/registration/gicp.hpp"
#include "core/registration/icp.hpp"
#include "core/registration/ndt.hpp"
#include "core/registration/pcl_registration.hpp"
#include "core/registration/vgicp.hpp"

namespace artslam {

namespace {

using AlignFunction = RegistrationResult (*)(const PreparedCloud&, const PreparedCloud&, const Eigen::Isometry3d&,
                                             const RegistrationConfig&);

// Every method is a free function of (target, source, guess, config); this binds one to a config.
class BoundRegistration final : public Registration {
 public:
  BoundRegistration(AlignFunction align, const RegistrationConfig& config) : align_(align), config_(config) {}
  RegistrationResult align(const PreparedCloud& target, const PreparedCloud& source,
                           const Eigen::Isometry3d& guess) const override {
    return align_(target, source, guess, config_);
  }

 private:
  AlignFunction align_;
  RegistrationConfig config_;
};

RegistrationResult vgicp_default(const PreparedCloud& target, const PreparedCloud& source,
                                 const Eigen::Isometry3d& guess, const RegistrationConfig& config) {
  return align_vgicp(target, source, guess, config);
}

AlignFunction function_for(RegistrationMethod method) {
  switch (method) {
    case RegistrationMethod::kGicp: return align_gicp;
    case RegistrationMethod::kVgicp: return vgicp_default;
    case RegistrationMethod::kIcp: return align_icp;
    case RegistrationMethod::kNdt: return align_ndt;
    case RegistrationMethod::kPclGicp: return align_pcl_gicp;
    case RegistrationMethod::kPclIcp: return align_pcl_icp;
    case RegistrationMethod::kPclNdt: return align_pcl_ndt;
  }
  return align_gicp;
}

}  // namespace

std::unique_ptr<Registration> make_registration(const RegistrationConfig& config) {
  return std::make_unique<BoundRegistration>(function_for(config.method), config);
}

}  // namespace artslam
