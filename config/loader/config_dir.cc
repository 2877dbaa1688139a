#include "config/loader/config_dir.h"

#include <cstdlib>
#include <filesystem>
#include <system_error>

#ifndef BRAKE_HIL_SOURCE_CONFIG_DIR
#define BRAKE_HIL_SOURCE_CONFIG_DIR "config"
#endif

namespace brake_hil::config {

namespace fs = std::filesystem;

std::string InstalledConfigDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec || exe.empty()) return "";
  return (exe.parent_path().parent_path() / "share" / "brake-hil" / "config").string();
}

std::string DefaultConfigPath(const std::string& rel) {
  std::error_code ec;
  const fs::path local = fs::path("config") / rel;
  if (fs::exists(local, ec)) return local.string();
  if (const char* env = std::getenv("BRAKE_HIL_CONFIG_DIR"); env != nullptr && *env != '\0') {
    const fs::path p = fs::path(env) / rel;
    if (fs::exists(p, ec)) return p.string();
  }
  if (const std::string installed = InstalledConfigDir(); !installed.empty()) {
    const fs::path p = fs::path(installed) / rel;
    if (fs::exists(p, ec)) return p.string();
  }
  return (fs::path(BRAKE_HIL_SOURCE_CONFIG_DIR) / rel).string();
}

}  // namespace brake_hil::config
