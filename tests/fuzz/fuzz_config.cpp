// SLAM config overlays (YAML), as a session's creation or reprocess applies them: a ConfigError naming the
// key, and a config that passes is valid.
#include "core/config/config.hpp"
#include "core/config/config_error.hpp"
#include "tests/fuzz/fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace artslam;
  SlamConfig config;
  try {
    apply_yaml(config, std::string(fuzz::text(data, size)), "fuzz overlay");
    validate(config, "fuzz overlay");
    to_yaml(config);
  } catch (const ConfigError&) {
  }
  return 0;
}
